#include "report/toy_report.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <system_error>

#include "assets/view3d_js.h"
#include "core/atomic_file.h"
#include "mesh/plane_cut.h"

namespace rolypoly::report {
namespace {

using analysis::ToyAnalysis;

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

// ---- SVG line plots -------------------------------------------------------------------

struct Series {
  std::string name, colour;
  std::vector<double> x, y;
  bool dashed = false;
};

struct Marker {
  double x, y;
  std::string colour, label;
};

std::string nice(double v) {
  std::string s = fmt::format("{:.3g}", v);
  return s;
}

double tick_step(double span) {
  const double raw = span / 6;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (raw <= m * p) return m * p;
  return 10 * p;
}

std::string line_plot(const std::string& title, const std::string& xlabel,
                      const std::string& ylabel, const std::vector<Series>& series,
                      const std::vector<Marker>& markers = {},
                      std::optional<std::pair<double, double>> xr = {},
                      std::optional<std::pair<double, double>> yr = {}) {
  // The legend has its own column right of the plot: it never covers a curve.
  bool legend = false;
  for (const Series& s : series) legend = legend || !s.name.empty();
  const double W = legend ? 820 : 640, H = 360, l = 72, r = legend ? 196 : 16, t = 34, b = 48;
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const Series& s : series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
    }
  if (xr) x0 = xr->first, x1 = xr->second;
  if (yr) y0 = yr->first, y1 = yr->second;
  if (!(x1 > x0)) x0 -= 1, x1 += 1;
  if (!(y1 > y0)) y0 -= 1, y1 += 1;
  const double pad = 0.05 * (y1 - y0);
  if (!yr) y0 -= pad, y1 += pad;
  auto X = [&](double x) { return l + (x - x0) / (x1 - x0) * (W - l - r); };
  auto Y = [&](double y) { return H - b - (y - y0) / (y1 - y0) * (H - t - b); };
  std::string o = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {} {}\" width=\"{}\" height=\"{}\" "
      "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
      "fill=\"white\"/>\n"
      "<text x=\"{}\" y=\"20\" font-size=\"14\" font-weight=\"bold\">{}</text>\n",
      W, H, W, H, l, esc(title));
  const double xs = tick_step(x1 - x0), ys = tick_step(y1 - y0);
  for (double v = std::ceil(x0 / xs) * xs; v <= x1 + 1e-9 * xs; v += xs)
    o += fmt::format(
        "<line x1=\"{0:.1f}\" x2=\"{0:.1f}\" y1=\"{1}\" y2=\"{2}\" stroke=\"#ddd\"/>"
        "<text x=\"{0:.1f}\" y=\"{3}\" text-anchor=\"middle\">{4}</text>\n",
        X(v), t, H - b, H - b + 16, nice(v));
  for (double v = std::ceil(y0 / ys) * ys; v <= y1 + 1e-9 * ys; v += ys)
    o += fmt::format(
        "<line x1=\"{0}\" x2=\"{1}\" y1=\"{2:.1f}\" y2=\"{2:.1f}\" stroke=\"#ddd\"/>"
        "<text x=\"{3}\" y=\"{4:.1f}\" text-anchor=\"end\">{5}</text>\n",
        l, W - r, Y(v), l - 6, Y(v) + 4, nice(v));
  o += fmt::format(
      "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#444\"/>\n", l, t,
      W - l - r, H - t - b);
  o += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>\n", (l + W - r) / 2,
                   H - 10, esc(xlabel));
  o += fmt::format(
      "<text transform=\"translate(18,{}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n",
      (t + H - b) / 2, esc(ylabel));
  o += fmt::format(
      "<clipPath id=\"c\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>\n", l, t,
      W - l - r, H - t - b);
  double ly = t + 14;
  for (const Series& s : series) {
    std::string pts;
    for (std::size_t i = 0; i < s.x.size(); ++i)
      pts += fmt::format("{:.1f},{:.1f} ", X(s.x[i]), Y(s.y[i]));
    o += fmt::format(
        "<polyline clip-path=\"url(#c)\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\"{} "
        "points=\"{}\"/>\n",
        s.colour, s.dashed ? " stroke-dasharray=\"5,4\"" : "", pts);
    if (!s.name.empty()) {
      o += fmt::format(
          "<line x1=\"{}\" x2=\"{}\" y1=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-width=\"2\"/>"
          "<text x=\"{}\" y=\"{}\">{}</text>\n",
          W - r + 12, W - r + 32, ly - 4, ly - 4, s.colour, W - r + 37, ly, esc(s.name));
      ly += 16;
    }
  }
  for (const Marker& m : markers)
    o += fmt::format(
        "<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"4\" fill=\"{}\"/><text x=\"{:.1f}\" y=\"{:.1f}\" "
        "fill=\"{}\">{}</text>\n",
        X(m.x), Y(m.y), m.colour, X(m.x) + 6, Y(m.y) - 6, m.colour, esc(m.label));
  o += "</svg>\n";
  return o;
}

// ---- the plots ------------------------------------------------------------------------

std::string tilt_svg(const ToyAnalysis& a) {
  const analysis::TiltAnalysis& t = a.tilt;
  std::vector<Series> series;
  std::vector<Marker> markers;
  const char* colours[] = {"#1f77b4", "#2ca02c", "#9467bd", "#8c564b"};
  std::vector<std::size_t> picks;
  const std::size_t n = t.curves.size();
  for (int q = 0; q < 4; ++q) picks.push_back(q * n / 4);
  std::size_t worst = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (t.curves[i].azimuth_deg == t.min_righting_azimuth_deg) worst = i;
  for (std::size_t k = 0; k < picks.size() + 1; ++k) {
    const std::size_t i = k < picks.size() ? picks[k] : worst;
    const analysis::TiltCurve& c = t.curves[i];
    Series s;
    s.name = fmt::format("azimuth {:.0f}°{}", c.azimuth_deg, k == picks.size() ? " (worst)" : "");
    s.colour = k < picks.size() ? colours[k] : "#d62728";
    s.dashed = k < picks.size() && k > 0;
    for (std::size_t j = 0; j < c.height_mm.size(); ++j) {
      s.x.push_back(j * t.tilt_step_deg);
      s.y.push_back(c.height_mm[j]);
    }
    series.push_back(std::move(s));
  }
  const analysis::TiltCurve& w = t.curves[worst];
  auto at = [&](double deg) {
    const std::size_t j = std::min(w.height_mm.size() - 1,
                                   static_cast<std::size_t>(std::lround(deg / t.tilt_step_deg)));
    return w.height_mm[j];
  };
  markers.push_back({w.righting_tilt_deg, at(w.righting_tilt_deg), "#d62728",
                     fmt::format("rights itself up to {:.1f}°", w.righting_tilt_deg)});
  markers.push_back(
      {w.leaves_base_deg, at(w.leaves_base_deg), "#ff7f0e",
       fmt::format("{} touches at {:.1f}°", analysis::to_string(w.leaves_to), w.leaves_base_deg)});
  return line_plot("Centre-of-mass height over tilt (support function of the hull)", "tilt (°)",
                   "centre of mass height (mm)", series, markers, std::pair(0.0, 180.0));
}

std::string polar_svg(const ToyAnalysis& a) {
  const double W = 420, cx = 210, cy = 215, R = 170;
  std::string o = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {0} 440\" width=\"{0}\" "
      "height=\"440\" "
      "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
      "fill=\"white\"/>\n"
      "<text x=\"10\" y=\"18\" font-size=\"14\" font-weight=\"bold\">Per azimuth: tilt limits "
      "(radius = tilt, 0–180°)</text>\n",
      W);
  for (int d = 30; d <= 180; d += 30)
    o += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"{:.1f}\" fill=\"none\" stroke=\"#ddd\"/>\n",
                     cx, cy, R * d / 180.0);
  // Ring labels on their ring, on a ray between the azimuth lines, over a white halo that
  // keeps the ring and the curves from running through them.
  for (int d = 30; d <= 180; d += 30) {
    const double rr = R * d / 180.0, az = 292.5 * std::numbers::pi / 180;
    o += fmt::format(
        "<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\" fill=\"#777\" font-size=\"10\" "
        "stroke=\"white\" stroke-width=\"3\" paint-order=\"stroke\">{}°</text>\n",
        cx + rr * std::cos(az), cy - rr * std::sin(az) + 3, d);
  }
  for (int az = 0; az < 360; az += 45)
    o += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#eee\"/>\n",
                     cx, cy, cx + R * std::cos(az * std::numbers::pi / 180),
                     cy - R * std::sin(az * std::numbers::pi / 180));
  auto ring = [&](auto value, const char* colour, const char* name, double ly) {
    std::string pts;
    for (const analysis::TiltCurve& c : a.tilt.curves) {
      const double rr = R * std::min(180.0, value(c)) / 180.0,
                   az = c.azimuth_deg * std::numbers::pi / 180;
      pts += fmt::format("{:.1f},{:.1f} ", cx + rr * std::cos(az), cy - rr * std::sin(az));
    }
    o += fmt::format("<polygon fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\" points=\"{}\"/>\n",
                     colour, pts);
    o += fmt::format(
        "<line x1=\"10\" x2=\"30\" y1=\"{0}\" y2=\"{0}\" stroke=\"{1}\" stroke-width=\"2\"/><text "
        "x=\"34\" "
        "y=\"{2}\">{3}</text>\n",
        ly, colour, ly + 4, name);
  };
  ring([](const analysis::TiltCurve& c) { return c.righting_tilt_deg; }, "#d62728",
       "largest self-righting tilt", 34);
  ring([](const analysis::TiltCurve& c) { return c.leaves_base_deg; }, "#ff7f0e",
       "contact leaves the base", 50);
  o += "</svg>\n";
  return o;
}

std::string rocking_svg(const ToyAnalysis& a) {
  const analysis::Rocking& r = a.rocking;
  Series s{"tilt", "#1f77b4", r.time_s, r.tilt_deg};
  std::vector<Series> series{s};
  if (r.settle_time_s > 0 && !r.settle_extrapolated)
    series.push_back({fmt::format("settled at {:.2f} s", r.settle_time_s),
                      "#2ca02c",
                      {r.settle_time_s, r.settle_time_s},
                      {-r.max_tilt_deg, r.max_tilt_deg},
                      true});
  return line_plot(fmt::format("Rocking from a push (planar, azimuth {:.0f}°): period {:.3f} s",
                               r.azimuth_deg, r.period_s),
                   "time (s)", "tilt (°)", series);
}

std::string tolerance_svg(const ToyAnalysis& a) {
  const analysis::ToleranceResult& t = a.tolerance;
  const double W = 640, H = 300, l = 56, r = 16, top = 34, b = 44;
  const int bins = 25;
  double hi = 0;
  for (double v : t.lean_deg)
    if (v < 90) hi = std::max(hi, v);
  hi = std::max(0.5, hi * 1.05);
  std::vector<int> count(bins + 1, 0);  // the last: no upright rest
  for (double v : t.lean_deg)
    ++count[v >= 90 ? bins : std::min(bins - 1, static_cast<int>(v / hi * bins))];
  const int most = std::max(1, *std::max_element(count.begin(), count.end()));
  std::string o = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {0} {1}\" width=\"{0}\" "
      "height=\"{1}\" "
      "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
      "fill=\"white\"/>\n"
      "<text x=\"{2}\" y=\"20\" font-size=\"14\" font-weight=\"bold\">Print tolerance: rest lean "
      "of {3} samples — rights "
      "itself in {4:.1f} %</text>\n",
      W, H, l, t.samples, 100 * t.all.probability);
  const double bw = (W - l - r) / (bins + 2);
  for (int i = 0; i <= bins; ++i) {
    const double h = (H - top - b) * count[i] / most;
    const double x = l + (i == bins ? bins + 1 : i) * bw;
    o += fmt::format(
        "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"{}\"/>\n", x,
        H - b - h, bw - 1, h, i == bins ? "#d62728" : "#1f77b4");
  }
  // Ticks at round leans, in degrees.
  const double step = tick_step(hi);
  for (double v = 0; v <= hi + 1e-9 * step; v += step)
    o += fmt::format(
        "<line x1=\"{0:.1f}\" x2=\"{0:.1f}\" y1=\"{1}\" y2=\"{2}\" stroke=\"#444\"/>"
        "<text x=\"{0:.1f}\" y=\"{3}\" text-anchor=\"middle\">{4}°</text>\n",
        l + v / hi * bins * bw, H - b, H - b + 4, H - b + 16, nice(v));
  o += fmt::format("<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">falls</text>\n",
                   l + (bins + 1.5) * bw, H - b + 16);
  o += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">rest lean (°)</text>\n",
                   (l + W - r) / 2, H - 8);
  o += fmt::format("<text x=\"{}\" y=\"{}\" fill=\"#555\">max count {}</text>\n", l + 4, top + 14,
                   most);
  o += "</svg>\n";
  return o;
}

// Cross-section through the axis (the plane y = 0): the parts' outlines, the infill cells
// cut by the plane coloured by their real fraction, the centre of mass and 1/(2a).
std::string section_svg(const design::Design& d) {
  std::vector<std::pair<Vec2, Vec2>> segments[2];
  const mesh::TriangleMesh* parts[2] = {&d.base_toy, &d.upper_toy};
  double xmin = 1e300, xmax = -1e300, zmax = 0;
  for (int p = 0; p < 2; ++p)
    for (const mesh::Triangle& tri : parts[p]->triangles) {
      std::vector<Vec2> cut;
      for (int e = 0; e < 3; ++e) {
        const Vec3& u = parts[p]->vertices[tri[e]];
        const Vec3& v = parts[p]->vertices[tri[(e + 1) % 3]];
        if ((u.y() < 0) == (v.y() < 0)) continue;
        const double s = u.y() / (u.y() - v.y());
        const Vec3 q = u + s * (v - u);
        cut.emplace_back(q.x(), q.z());
      }
      if (cut.size() == 2) {
        segments[p].emplace_back(cut[0], cut[1]);
        for (const Vec2& q : cut)
          xmin = std::min(xmin, q.x()), xmax = std::max(xmax, q.x()), zmax = std::max(zmax, q.y());
      }
    }
  if (!(xmax > xmin)) xmin = -1, xmax = 1, zmax = 1;
  const double W = 520, H = 520, pad = 30;
  const double span = std::max(xmax - xmin, zmax) * 1.1;
  const double s = (W - 2 * pad) / span;
  const double xc = 0.5 * (xmin + xmax);
  auto X = [&](double x) { return W / 2 + (x - xc) * s; };
  auto Y = [&](double z) { return H - pad - z * s; };
  std::string o = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {0} {1}\" width=\"{0}\" "
      "height=\"{1}\" "
      "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
      "fill=\"white\"/>\n"
      "<text x=\"10\" y=\"18\" font-size=\"14\" font-weight=\"bold\">Cross-section through the "
      "axis (y = 0)</text>\n",
      W, H);
  // Cells of the grid row that the plane cuts.
  const mass::Grid& g = d.grid;
  if (g.size() > 0 && g.cell_mm > 0) {
    const int j = static_cast<int>(std::floor((0.0 - g.origin.y()) / g.cell_mm));
    if (j >= 0 && j < g.ny)
      for (int k = 0; k < g.nz; ++k)
        for (int i = 0; i < g.nx; ++i) {
          const double f = d.cell_fraction[g.index(i, j, k)];
          if (f <= 0) continue;
          const Vec3 lo = g.cell_min(i, j, k);
          const int red = static_cast<int>(40 + 200 * f), blue = static_cast<int>(230 - 190 * f);
          o += fmt::format(
              "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" "
              "fill=\"rgb({},120,{})\" "
              "fill-opacity=\"0.55\"/>\n",
              X(lo.x()), Y(lo.z() + g.cell_mm), g.cell_mm * s, g.cell_mm * s, red, blue);
        }
  }
  const char* colours[2] = {"#444", "#000"};
  for (int p = 0; p < 2; ++p) {
    std::string path;
    for (const auto& [u, v] : segments[p])
      path += fmt::format("M{:.1f} {:.1f}L{:.1f} {:.1f}", X(u.x()), Y(u.y()), X(v.x()), Y(v.y()));
    o += fmt::format("<path d=\"{}\" stroke=\"{}\" stroke-width=\"1.2\" fill=\"none\"/>\n", path,
                     colours[p]);
  }
  o += fmt::format(
      "<line x1=\"{0:.1f}\" x2=\"{0:.1f}\" y1=\"{1:.1f}\" y2=\"{2:.1f}\" stroke=\"#999\" "
      "stroke-dasharray=\"4,4\"/>\n",
      X(0), Y(0), Y(zmax));
  o += fmt::format(
      "<line x1=\"{:.1f}\" x2=\"{:.1f}\" y1=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#999\"/>\n", pad,
      W - pad, Y(0), Y(0));
  const Vec3& cm = d.check.whole.center_of_mass_mm;
  const double R = d.check.righting_height_mm;
  o += fmt::format(
      "<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"5\" fill=\"#d00\"/><text x=\"{:.1f}\" "
      "y=\"{:.1f}\">centre of "
      "mass, {:.2f} mm</text>\n",
      X(cm.x()), Y(cm.z()), X(cm.x()) + 8, Y(cm.z()) + 4, cm.z());
  o += fmt::format(
      "<line x1=\"{:.1f}\" x2=\"{:.1f}\" y1=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#080\" "
      "stroke-width=\"2\"/>"
      "<text x=\"{:.1f}\" y=\"{:.1f}\" fill=\"#080\">1/(2a) = {:.2f} mm</text>\n",
      X(-6), X(6), Y(R), Y(R), X(8), Y(R) - 4, R);
  o += "</svg>\n";
  return o;
}

// ---- the 3D view's data ---------------------------------------------------------------

struct ViewPart {
  std::vector<Vec3> v;
  std::vector<mesh::Triangle> t;
  std::vector<double> f;  // per triangle: the infill fraction under it
  double alpha = 1.0;
};

// Vertex clustering: a few thousand triangles are enough to see the toy.
ViewPart decimated(const mesh::TriangleMesh& m, double cell) {
  ViewPart p;
  const mesh::BoundingBox box = mesh::bounding_box(m);
  std::map<std::array<long, 3>, std::uint32_t> cluster;
  std::vector<std::uint32_t> map(m.vertices.size());
  std::vector<int> count;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const Vec3 q = (m.vertices[i] - box.min) / cell;
    const std::array<long, 3> key{std::lround(std::floor(q.x())), std::lround(std::floor(q.y())),
                                  std::lround(std::floor(q.z()))};
    auto [it, fresh] = cluster.try_emplace(key, static_cast<std::uint32_t>(p.v.size()));
    if (fresh) p.v.push_back(Vec3::Zero()), count.push_back(0);
    p.v[it->second] += m.vertices[i];
    ++count[it->second];
    map[i] = it->second;
  }
  for (std::size_t i = 0; i < p.v.size(); ++i) p.v[i] /= count[i];
  for (const mesh::Triangle& t : m.triangles) {
    const mesh::Triangle q{map[t[0]], map[t[1]], map[t[2]]};
    if (q[0] != q[1] && q[1] != q[2] && q[0] != q[2]) p.t.push_back(q);
  }
  return p;
}

double fraction_near(const design::Design& d, const Vec3& p) {
  const mass::Grid& g = d.grid;
  if (g.size() == 0) return 1.0;
  const int ci = static_cast<int>(std::floor((p.x() - g.origin.x()) / g.cell_mm));
  const int cj = static_cast<int>(std::floor((p.y() - g.origin.y()) / g.cell_mm));
  const int ck = static_cast<int>(std::floor((p.z() - g.origin.z()) / g.cell_mm));
  double best = 1e300, f = 1.0;
  for (int k = ck - 2; k <= ck + 2; ++k)
    for (int j = cj - 2; j <= cj + 2; ++j)
      for (int i = ci - 2; i <= ci + 2; ++i) {
        if (i < 0 || j < 0 || k < 0 || i >= g.nx || j >= g.ny || k >= g.nz) continue;
        const std::size_t c = g.index(i, j, k);
        if (d.cell_fraction[c] <= 0) continue;
        const double dist = (g.cell_center(c) - p).squaredNorm();
        if (dist < best) best = dist, f = d.cell_fraction[c];
      }
  return f;
}

std::string view_json(const design::Design& d) {
  const mesh::BoundingBox ub = mesh::bounding_box(d.upper_toy), bb = mesh::bounding_box(d.base_toy);
  const Vec3 lo = ub.min.cwiseMin(bb.min), hi = ub.max.cwiseMax(bb.max);
  const double size = (hi - lo).maxCoeff();
  ViewPart upper = decimated(d.upper_toy, size / 56);
  ViewPart base = decimated(d.base_toy, size / 40);
  for (const mesh::Triangle& t : upper.t)
    upper.f.push_back(fraction_near(d, (upper.v[t[0]] + upper.v[t[1]] + upper.v[t[2]]) / 3));
  base.f.assign(base.t.size(), 1.0);
  upper.alpha = 0.8;
  double fmin = 1.0, fmax = 0.0;
  for (const design::InfillLevel& l : d.levels)
    fmin = std::min(fmin, l.fraction), fmax = std::max(fmax, l.fraction);
  fmax = std::max(fmax, 1.0);
  if (fmin > fmax) fmin = 0;
  auto part = [](const ViewPart& p) {
    std::string s = "{\"v\":[";
    for (std::size_t i = 0; i < p.v.size(); ++i)
      s += fmt::format("{}{:.2f},{:.2f},{:.2f}", i ? "," : "", p.v[i].x(), p.v[i].y(), p.v[i].z());
    s += "],\"t\":[";
    for (std::size_t i = 0; i < p.t.size(); ++i)
      s += fmt::format("{}{},{},{}", i ? "," : "", p.t[i][0], p.t[i][1], p.t[i][2]);
    s += "],\"f\":[";
    for (std::size_t i = 0; i < p.f.size(); ++i) s += fmt::format("{}{:.3f}", i ? "," : "", p.f[i]);
    return s + fmt::format("],\"alpha\":{:.2f}}}", p.alpha);
  };
  const Vec3 c = 0.5 * (lo + hi);
  const Vec3& cm = d.check.whole.center_of_mass_mm;
  return fmt::format(
      "{{\"parts\":[{},{}],\"center\":[{:.3f},{:.3f},{:.3f}],\"size\":{:.3f},\"top\":{:.3f},"
      "\"cm\":[{:.4f},{:.4f},{:.4f}],\"righting\":{:.4f},\"fmin\":{:.4f},\"fmax\":{:.4f}}}",
      part(base), part(upper), c.x(), c.y(), c.z(), size, hi.z(), cm.x(), cm.y(), cm.z(),
      d.check.righting_height_mm, fmin, fmax);
}

// ---- the page -------------------------------------------------------------------------

// Assembly seen from above (README "Designing a toy"): L's flat top and rim, U's foot at its
// place on it (shifted when the design moved U), the axis, and the peg or the jig's skirt.
std::string assembly_svg(const design::Design& d, bool jig) {
  const double r = d.base.radius_mm, h = d.base.height_mm();
  const double extent = 1.15 * std::max(r, d.upper.footprint_radius_mm + d.shift_mm.norm());
  const double size = 300, s = size / (2 * extent);
  auto X = [&](double x) { return size / 2 + x * s; };
  auto Y = [&](double y) { return size / 2 - y * s; };
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} "
      "{1}\" font-family=\"sans-serif\" font-size=\"11\">\n",
      size, size + 34);
  if (jig)
    svg += fmt::format(
        "<circle cx=\"{}\" cy=\"{}\" r=\"{:.1f}\" fill=\"none\" stroke=\"#c80\" "
        "stroke-width=\"3\" stroke-dasharray=\"6 3\"/>\n",
        X(0), Y(0), (r + 1.7) * s);
  svg +=
      fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"{:.1f}\" fill=\"#e8e8f4\" stroke=\"#446\"/>\n",
                  X(0), Y(0), r * s);
  Result<std::vector<std::vector<Vec2>>> foot = mesh::plane_section(d.upper_toy, h + 0.05);
  if (foot) {
    std::string path;
    for (const auto& loop : *foot) {
      for (std::size_t i = 0; i < loop.size(); ++i)
        path += fmt::format("{}{:.1f},{:.1f}", i == 0 ? "M" : "L", X(loop[i].x()), Y(loop[i].y()));
      path += "Z";
    }
    svg += "<path d=\"" + path +
           "\" fill=\"#f0a050\" fill-opacity=\"0.8\" stroke=\"#a50\" fill-rule=\"evenodd\"/>\n";
  }
  if (d.upper.peg.present) {
    const Vec2 c = d.upper.peg.center_mm + d.shift_mm;
    svg += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{:.1f}\" fill=\"#446\"/>\n",
                       X(c.x()), Y(c.y()), d.upper.peg.radius_mm * s);
  }
  const Vec2 u = d.shift_mm;
  svg += fmt::format(
      "<path d=\"M{0:.1f},{1:.1f}h12M{0:.1f},{1:.1f}h-12M{0:.1f},{1:.1f}v12M{0:.1f},{1:.1f}v-12\" "
      "stroke=\"#080\" stroke-width=\"1.5\"/>\n",
      X(0), Y(0));
  svg += fmt::format(
      "<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"3\" fill=\"none\" stroke=\"#b00\" "
      "stroke-width=\"1.5\"/>\n",
      X(u.x()), Y(u.y()));
  svg += fmt::format(
      "<text x=\"4\" y=\"{:.0f}\" font-size=\"10\">top view · green: L's axis · orange: U's "
      "foot{}</text>\n<text x=\"4\" y=\"{:.0f}\" font-size=\"10\">red: U's footprint centre, "
      "{:.2f} mm from L's ({:+.2f}, {:+.2f}) mm</text>\n",
      size + 14, jig ? " · dashed: the jig's skirt" : "", size + 28, u.norm(), u.x(), u.y());
  return svg + "</svg>\n";
}

// The steps a maker follows, in order.
std::string assembly_steps(const design::Design& d, bool jig) {
  std::string steps =
      "<ol>\n<li>Print <code>upper.stl</code> standing on its flat cut face and "
      "<code>base.stl</code> on its flat top, dome up (no supports)";
  if (jig) steps += ", and <code>jig.stl</code> as it lies (plate down, skirt up)";
  steps += ".</li>\n";
  if (d.pocket)
    steps += "<li>When L's print pauses, drop the weight into its cavity and resume.</li>\n";
  steps += "<li>Stand L dome down in a cup or a roll of tape, its flat top level.</li>\n";
  if (d.upper.peg.present) {
    steps += fmt::format(
        "<li>Glue U's flat bottom onto L's flat top with L's {:.1f} mm peg in U's socket: the "
        "peg sets the place.</li>\n",
        2 * d.upper.peg.radius_mm);
  } else if (jig) {
    steps +=
        "<li>Lay the jig on L's flat top, its skirt over L's rim. Put glue on U's flat bottom and "
        "set U's foot into the jig's cut-out (the cut-out has U's shape: one way round fits). "
        "Press down until U's bottom meets L's top.</li>\n<li>When the glue holds, lift the jig "
        "off.</li>\n";
  } else {
    steps += fmt::format(
        "<li>Glue U's flat bottom onto L's flat top with U's footprint centre {:.2f} mm from L's "
        "centre, as drawn.</li>\n",
        d.shift_mm.norm());
  }
  steps += "<li>Let the glue set before the first push.</li>\n</ol>\n";
  return steps;
}

struct Row {
  std::string what, value;
};

std::string table(const std::vector<Row>& rows) {
  std::string o = "<table>\n";
  for (const Row& r : rows)
    o += "<tr><th>" + esc(r.what) + "</th><td>" + esc(r.value) + "</td></tr>\n";
  return o + "</table>\n";
}

// Each part's filament, its mass and how to print it; the candidates of --base-material auto.
std::string materials_html(const design::Design& d, const ReportMaterials& m) {
  if (!m.upper || !m.base) return "";
  const design::ToyCheck& c = d.check;
  auto part = [](const print_model::Material& mat, double mass_g) {
    std::string s = fmt::format("{}: {:.2f} g/cm³ filament", mat.name, mat.density_g_cm3);
    if (mat.extrusion_multiplier != 1.0)
      s += fmt::format(", {:.0f} % flow: {:.2f} g/cm³ as printed", 100 * mat.extrusion_multiplier,
                       mat.printed_density_g_cm3());
    s += fmt::format("; {:.2f} g", mass_g);
    const std::string how = mat.print_note.empty() ? mat.print_summary() : mat.print_note;
    if (!how.empty()) s += ". " + how;
    return s;
  };
  std::vector<Row> rows = {{"U (upper part)", part(*m.upper, c.upper.mass_g)},
                           {"L (base)", part(*m.base, c.base.mass_g)},
                           {"L / U mass", fmt::format("{:.2f}", c.base.mass_g / c.upper.mass_g)}};
  std::string h = "<h2>Materials</h2>\n" + table(rows);
  if (m.choice) {
    h += "<table><tr><th>base material</th><th>eq. 23</th><th>amplitude</th><th>margin R − "
         "c_M</th><th>lean from 0.1 mm</th><th>U glued 0.1 mm off</th><th>L mass</th><th></th>"
         "</tr>\n";
    for (std::size_t i = 0; i < m.choice->trials.size(); ++i) {
      const design::MaterialTrial& t = m.choice->trials[i];
      if (!t.designed) {
        h += "<tr><td>" + esc(t.material.id) + "</td><td colspan=\"7\">failed: " + esc(t.failure) +
             "</td></tr>\n";
        continue;
      }
      h += fmt::format(
          "<tr><td>{}</td><td>{:.4f}</td><td>{:.2f}°</td><td>{:.2f} mm</td><td>{:.2f}°</td>"
          "<td>{:.2f}°</td><td>{:.1f} g</td><td>{}</td></tr>\n",
          esc(t.material.id), t.fit.objective, t.check.amplitude_deg, t.check.margin_mm,
          t.check.lean_per_0_1mm_deg, t.check.lean_per_0_1mm_glue_deg, t.check.base.mass_g,
          i == m.choice->chosen ? "chosen"
                                : (t.check.rights_itself() ? "" : "does not right itself"));
    }
    h += "</table>\n";
    if (m.choice->gain)
      h += fmt::format(
          "<p>The {} base against {} alone: swing amplitude {:+.2f}°, margin {:+.2f} mm, lean "
          "from 0.1 mm sideways error {:+.2f}°, from U glued 0.1 mm off {:+.2f}°, eq. 23 "
          "{:+.4f}.</p>\n",
          esc(m.choice->trials[m.choice->chosen].material.name),
          esc(m.choice->trials[*m.choice->reference].material.name), m.choice->gain->amplitude_deg,
          m.choice->gain->margin_mm, m.choice->gain->lean_per_0_1mm_deg,
          m.choice->gain->lean_per_0_1mm_glue_deg, m.choice->gain->objective);
  }
  return h;
}

}  // namespace

ToyReport toy_report(const design::Design& d, const ToyAnalysis& a, const std::string& title,
                     const ReportOptions& options) {
  ToyReport rep;
  rep.svgs = {{"tilt.svg", tilt_svg(a)},           {"tilt_polar.svg", polar_svg(a)},
              {"rocking.svg", rocking_svg(a)},     {"section.svg", section_svg(d)},
              {"tolerance.svg", tolerance_svg(a)}, {"assembly.svg", assembly_svg(d, options.jig)}};
  const design::ToyCheck& c = d.check;
  const analysis::TiltAnalysis& t = a.tilt;
  const analysis::Rocking& r = a.rocking;
  const analysis::ToleranceResult& tol = a.tolerance;
  const analysis::FlatSpots& f = a.flat;

  std::vector<Row> toy = {
      {"mass", fmt::format("{:.2f} g (U {:.2f} g, L {:.2f} g)", c.whole.mass_g, c.upper.mass_g,
                           c.base.mass_g)},
      {"centre of mass", fmt::format("({:.3f}, {:.3f}, {:.3f}) mm", c.whole.center_of_mass_mm.x(),
                                     c.whole.center_of_mass_mm.y(), c.whole.center_of_mass_mm.z())},
      {"inertia about it (xx, yy, zz)",
       fmt::format("{:.0f}, {:.0f}, {:.0f} g·mm²", c.whole.inertia_g_mm2(0, 0),
                   c.whole.inertia_g_mm2(1, 1), c.whole.inertia_g_mm2(2, 2))},
      {"base", fmt::format("a = {:.5f} /mm, r = {:.2f} mm, height {:.2f} mm", d.base.a_per_mm,
                           d.base.radius_mm, d.base.height_mm())},
      {"righting point 1/(2a)", fmt::format("{:.2f} mm", c.righting_height_mm)},
      {"margin R − c_M", fmt::format("{:.2f} mm (2a·c_M = {:.3f})", c.margin_mm, c.margin_ratio)},
      {"infill levels",
       [&] {
         std::string s;
         for (const design::InfillLevel& l : d.levels)
           s += fmt::format("{}{:.1f} % nominal = {:.3f} real ({:.0f} mm³)", s.empty() ? "" : "; ",
                            l.nominal_percent, l.fraction, l.infill_volume_mm3);
         return s.empty() ? std::string("none (U prints solid)") : s;
       }()},
  };
  std::vector<Row> tilt = {
      {"rest", t.upright ? fmt::format("upright (within {:.2f}°)", t.rest_tilt_deg)
                         : fmt::format("tilted {:.2f}° towards azimuth {:.0f}°", t.rest_tilt_deg,
                                       t.rest_azimuth_deg)},
      {"largest self-righting tilt (worst azimuth)",
       fmt::format("{:.2f}° at azimuth {:.0f}°", t.min_righting_tilt_deg,
                   t.min_righting_azimuth_deg)},
      {"contact leaves the base (earliest)",
       fmt::format("{:.2f}° at azimuth {:.0f}°: {} touches", t.min_leaves_base_deg,
                   t.min_leaves_base_azimuth_deg, analysis::to_string(t.min_leaves_base_to))},
      {"paper's amplitude atan(2ar)", fmt::format("{:.2f}°", c.amplitude_deg)},
      {"energy barrier (lowest)",
       fmt::format("{:.3f} mJ = {:.2f} g·mm at azimuth {:.0f}°", t.min_barrier_mj,
                   t.min_barrier_mj / (analysis::kGravity_mm_s2 * 1e-6),
                   t.min_barrier_azimuth_deg)},
      {"centre of mass upright", fmt::format("{:.3f} mm above the floor", t.upright_height_mm)},
      {"hull", fmt::format("{} vertices, {} faces; {} azimuths × {:.0f}° tilt steps",
                           a.hull_vertices, a.hull_faces, t.curves.size(), t.tilt_step_deg)},
  };
  std::vector<Row> flat = {
      {"base facet angle", fmt::format("{:.3f}°", f.facet_angle_deg)},
      {"stall on facets",
       fmt::format("{:.2f}° (estimate facet × R / (2|R − c_M|) = {:.2f}°){}", f.facet_stall_deg,
                   f.facet_stall_estimate_deg, f.facets_ok ? "" : " — over the limit")},
      {"layer height; flat at the tip", fmt::format("{:.2f} mm; radius √(t/a) = {:.2f} mm",
                                                    f.layer_height_mm, f.layer_flat_radius_mm)},
      {"stall on layer terraces",
       fmt::format("{:.2f}° (first terrace {:.2f}°, estimate {:.1f}°){}", f.layer_stall_deg,
                   f.layer_facet_angle_deg, f.layer_stall_estimate_deg,
                   f.layers_ok ? "" : " — over the limit")},
      {"margin that keeps the layer stall under " + fmt::format("{:.0f}°", f.limit_deg),
       f.layer_margin_needed > 0 ? fmt::format("2a·c_M ≤ {:.3f}", f.layer_margin_needed)
                                 : std::string("none")},
  };
  std::vector<Row> rock = {
      {"plane", fmt::format("azimuth {:.0f}° (planar rolling without slipping)", r.azimuth_deg)},
      {"push", fmt::format("{:.3f} rad/s (reaches {:.1f}°)", r.push_rad_s, r.max_tilt_deg)},
      {"period, simulated", fmt::format("{:.4f} s", r.period_s)},
      {"period, 2π √((I_c + m c_M²) / (m g (R − c_M)))",
       r.formula_period_s > 0
           ? fmt::format("{:.4f} s (I_c = {:.0f} g·mm²)", r.formula_period_s, r.inertia_g_mm2)
           : std::string("none: c_M ≥ R")},
      {"settle time (within ±0.5°)",
       r.settle_time_s < 0 ? std::string("not within the simulated time")
       : r.settle_extrapolated
           ? fmt::format("about {:.1f} s (extrapolated from the decay of the swings)",
                         r.settle_time_s)
           : fmt::format("{:.2f} s", r.settle_time_s)},
      {"final tilt", fmt::format("{:.2f}°{}", r.final_tilt_deg, r.fell_over ? " (fell over)" : "")},
  };
  const analysis::Verdict verdict = options.verdict.value_or(analysis::toy_verdict(c, a, 0.95));
  std::vector<Row> tolr = {
      {"samples (seed)", fmt::format("{} ({})", tol.samples, tol.seed)},
      {"probability that it rights itself", fmt::format("{:.1f} %", 100 * tol.all.probability)},
      {"expected lean; 95th percentile; worst",
       fmt::format("{:.2f}°; {:.2f}°; {:.2f}°", tol.all.mean_lean_deg, tol.all.p95_lean_deg,
                   tol.all.max_lean_deg)},
      {"each error alone (infill, density, glue, base)",
       fmt::format("{:.1f} %, {:.1f} %, {:.1f} %, {:.1f} %", 100 * tol.infill_only.probability,
                   100 * tol.density_only.probability, 100 * tol.glue_only.probability,
                   100 * tol.base_only.probability)},
      {"verdict", verdict.success_share < verdict.min_success
                      ? "FLAGGED: " + tol.advice
                      : fmt::format("at least {:.0f} %", 100 * verdict.min_success)},
  };

  std::string warnings;
  for (const std::string& w : a.warnings) warnings += "<li>" + esc(w) + "</li>\n";
  for (const std::string& n : d.notes) warnings += "<li class=\"note\">" + esc(n) + "</li>\n";

  std::string& h = rep.html;
  h = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>rolypoly: " +
      esc(title) +
      "</title>\n<style>\n"
      "body{font-family:sans-serif;margin:1.5em;color:#222;background:#fff;max-width:1300px}"
      "h1{font-size:1.5em}h2{font-size:1.15em;margin-top:1.4em;border-bottom:1px solid #ccc}"
      "table{border-collapse:collapse;margin:.5em "
      "0}th{text-align:left;font-weight:normal;color:#555;padding:2px 14px 2px 0}"
      "td{padding:2px 0}.grid{display:flex;flex-wrap:wrap;gap:16px;align-items:flex-start}"
      ".verdict{font-size:1.2em;font-weight:bold}.ok{color:#080}.bad{color:#b00}li.note{color:#555}"
      "canvas{border:1px solid "
      "#ccc;cursor:grab}svg{max-width:100%;height:auto}\n</style></head>\n<body>\n";
  h += "<h1>rolypoly: " + esc(title) + "</h1>\n";
  h += fmt::format("<p class=\"verdict {}\">{}</p>\n", verdict.ok() ? "ok" : "bad",
                   esc(verdict.headline));
  if (!warnings.empty()) h += "<ul>\n" + warnings + "</ul>\n";
  h += "<h2>Assembly</h2>\n<div class=\"grid\"><div>" + assembly_steps(d, options.jig) +
       "</div><div>" + rep.svgs.back().second + "</div></div>\n";
  h += "<div class=\"grid\"><div><h2>The toy, coloured by infill density</h2>\n"
       "<canvas id=\"view3d\" width=\"560\" height=\"560\"></canvas>\n"
       "<p><small id=\"view3d-status\">3D view not drawn (JavaScript off?)</small> · drag to turn "
       "· red dot: centre of "
       "mass · green: 1/(2a)</p>\n";
  h += fmt::format(
      "<svg width=\"300\" height=\"30\"><defs><linearGradient id=\"g\"><stop offset=\"0\" "
      "stop-color=\"rgb(40,110,230)\"/><stop offset=\"1\" "
      "stop-color=\"rgb(240,110,40)\"/></linearGradient>"
      "</defs><rect width=\"200\" height=\"14\" fill=\"url(#g)\"/><text x=\"0\" y=\"27\" "
      "font-size=\"11\">"
      "sparse</text><text x=\"200\" y=\"27\" font-size=\"11\" "
      "text-anchor=\"end\">solid</text></svg>\n");
  h += "</div><div><h2>Toy</h2>\n" + table(toy) + "<h2>Cross-section</h2>\n" + rep.svgs[3].second +
       "</div></div>\n";
  h += materials_html(d, options.materials);
  h += "<h2>Tilt in every direction</h2>\n<div class=\"grid\"><div>" + rep.svgs[0].second +
       "</div><div>" + rep.svgs[1].second + "</div></div>\n" + table(tilt);
  h += "<h2>Flat spots</h2>\n" + table(flat);
  h += "<h2>Rocking</h2>\n" + rep.svgs[2].second + table(rock);
  h += "<h2>Print tolerance (Monte-Carlo)</h2>\n" + rep.svgs[4].second + table(tolr);
  h += "<p><small>Errors, uniform: infill fraction ±3 % per level and ±3 % per region, material "
       "density ±3 % per part, "
       "U glued up to 0.3 mm off the axis, base a ±1 % and r ±0.1 mm. Rights itself: c_M below "
       "1/(2a) and resting "
       "within 5° of upright on the dome. Plots: tilt.svg, tilt_polar.svg, rocking.svg, "
       "section.svg, tolerance.svg."
       "</small></p>\n";
  h += "<script type=\"application/json\" id=\"toy-data\">" + view_json(d) + "</script>\n";
  h += std::string("<script>\n") + assets::kView3dJs + "</script>\n</body></html>\n";
  return rep;
}

Status write_toy_report(const design::Design& d, const ToyAnalysis& a, const std::string& title,
                        const std::filesystem::path& folder, const ReportOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(folder, ec);
  if (ec)
    return make_error(ErrorCode::kIo, "cannot create the folder: " + ec.message(), folder.string());
  const ToyReport rep = toy_report(d, a, title, options);
  for (const auto& [name, svg] : rep.svgs)
    if (Status s = write_file_atomically(folder / name, svg); !s) return s;
  return write_file_atomically(folder / "report.html", rep.html);
}

}  // namespace rolypoly::report
