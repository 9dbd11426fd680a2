#include "analysis/tilt.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <functional>
#include <numbers>

#include "optimize_1d.h"

namespace rolypoly::analysis {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// h along one meridian, remembering the last support vertex so that nearby queries walk
// only a few steps.
class Meridian {
 public:
  Meridian(const ToyModel& model, const ConvexHull& hull, double azimuth_rad, std::uint32_t start)
      : model_(model), hull_(hull), azimuth_rad_(azimuth_rad), hint_(start) {}

  double height(double tilt_rad) {
    const Support s = support(hull_, down_direction(tilt_rad, azimuth_rad_),
                              model_.whole.center_of_mass_mm, hint_);
    hint_ = s.vertex;
    return s.value;
  }
  ContactPart contact(double tilt_rad) {
    height(tilt_rad);
    return model_.part[hull_.source[hint_]];
  }
  std::uint32_t hint() const { return hint_; }
  void set_hint(std::uint32_t v) { hint_ = v; }

 private:
  const ToyModel& model_;
  const ConvexHull& hull_;
  double azimuth_rad_;
  std::uint32_t hint_;
};

TiltCurve analyse_meridian(const ToyModel& model, const ConvexHull& hull, double azimuth_deg,
                           double step_deg, std::uint32_t bottom_vertex) {
  TiltCurve c;
  c.azimuth_deg = azimuth_deg;
  const int n = static_cast<int>(std::lround(180.0 / step_deg));
  const double step = step_deg * kDeg;
  Meridian m(model, hull, azimuth_deg * kDeg, bottom_vertex);
  std::vector<std::uint32_t> hints(n + 1);
  c.height_mm.resize(n + 1);
  c.contact.resize(n + 1);
  for (int k = 0; k <= n; ++k) {
    c.height_mm[k] = m.height(k * step);
    hints[k] = m.hint();
    c.contact[k] = model.part[hull.source[m.hint()]];
  }
  const std::vector<double>& h = c.height_mm;
  auto f = [&](double t) { return m.height(t); };
  auto window = [&](int k) {
    m.set_hint(hints[std::clamp(k, 0, n)]);
    return std::pair(std::max(0, k - 1) * step, std::min(n, k + 1) * step);
  };

  // Rolling down from upright to the first minimum.
  int k = 0;
  while (k < n && h[k + 1] < h[k]) ++k;
  double rest_h = h[k];
  {
    auto [lo, hi] = k == 0 ? std::pair(0.0, step) : window(k);
    m.set_hint(hints[k]);
    const Extremum e = golden_minimum(f, lo, hi, 1e-9);
    if (e.value < rest_h) {
      rest_h = e.value;
      c.rest_tilt_deg = e.x / kDeg;
    } else {
      c.rest_tilt_deg = k * step_deg;
    }
  }
  // Climbing from there to the first maximum.
  int j = k;
  while (j < n && h[j + 1] >= h[j]) ++j;
  double top_h = h[j];
  if (j == n) {
    c.righting_tilt_deg = 180.0;
  } else {
    auto [lo, hi] = window(j);
    const Extremum e = golden_maximum(f, lo, hi, 1e-9);
    c.righting_tilt_deg = e.value > top_h ? e.x / kDeg : j * step_deg;
    top_h = std::max(top_h, e.value);
  }
  c.barrier_mm = top_h - rest_h;
  c.barrier_mj = energy_mj(model.whole.mass_g, c.barrier_mm);

  // Where the contact leaves the dome.
  for (int q = 1; q <= n; ++q) {
    if (c.contact[q] == ContactPart::kBase) continue;
    double lo = (q - 1) * step, hi = q * step;
    m.set_hint(hints[q - 1]);
    for (int it = 0; it < 40 && hi - lo > 1e-10; ++it) {
      const double mid = 0.5 * (lo + hi);
      (m.contact(mid) == ContactPart::kBase ? lo : hi) = mid;
    }
    c.leaves_base_deg = hi / kDeg;
    c.leaves_to = c.contact[q];
    break;
  }
  return c;
}

// Nelder–Mead on the tilt vector t (tilt |t| towards azimuth atan2(t_y, t_x)): the rest
// reached from upright, wherever it lies (not only on the 1° meridians).
Vec2 descend_from_upright(const std::function<double(const Vec2&)>& f, double initial_rad) {
  std::array<Vec2, 3> x = {Vec2(0, 0), Vec2(initial_rad, 0), Vec2(0, initial_rad)};
  std::array<double, 3> v = {f(x[0]), f(x[1]), f(x[2])};
  for (int it = 0; it < 2000; ++it) {
    std::array<int, 3> o = {0, 1, 2};
    std::sort(o.begin(), o.end(), [&](int a, int b) { return v[a] < v[b]; });
    const int best = o[0], mid = o[1], worst = o[2];
    const double size = std::max((x[mid] - x[best]).norm(), (x[worst] - x[best]).norm());
    if (size < 1e-9) break;
    const Vec2 centre = 0.5 * (x[best] + x[mid]);
    const Vec2 xr = centre + (centre - x[worst]);
    const double vr = f(xr);
    if (vr < v[best]) {
      const Vec2 xe = centre + 2.0 * (centre - x[worst]);
      const double ve = f(xe);
      if (ve < vr)
        x[worst] = xe, v[worst] = ve;
      else
        x[worst] = xr, v[worst] = vr;
    } else if (vr < v[mid]) {
      x[worst] = xr, v[worst] = vr;
    } else {
      const Vec2 xc = vr < v[worst] ? Vec2(centre + 0.5 * (xr - centre))
                                    : Vec2(centre + 0.5 * (x[worst] - centre));
      const double vc = f(xc);
      if (vc < std::min(vr, v[worst])) {
        x[worst] = xc, v[worst] = vc;
      } else {
        for (int i : {mid, worst}) x[i] = x[best] + 0.5 * (x[i] - x[best]), v[i] = f(x[i]);
      }
    }
  }
  int best = 0;
  for (int i = 1; i < 3; ++i)
    if (v[i] < v[best]) best = i;
  return x[best];
}

}  // namespace

Vec3 down_direction(double tilt_rad, double azimuth_rad) {
  const double s = std::sin(tilt_rad);
  return {s * std::cos(azimuth_rad), s * std::sin(azimuth_rad), -std::cos(tilt_rad)};
}

TiltAnalysis analyse_tilt(const ToyModel& model, const ConvexHull& hull,
                          const TiltSettings& settings) {
  assert(!hull.empty() && model.whole.mass_g > 0);
  TiltAnalysis a;
  a.tilt_step_deg = settings.tilt_step_deg;
  a.hull_vertices = hull.vertices.size();
  const Vec3& cm = model.whole.center_of_mass_mm;
  const Support bottom = support(hull, Vec3(0, 0, -1), cm, 0);
  a.upright_height_mm = bottom.value;

  const int meridians = static_cast<int>(std::lround(360.0 / settings.azimuth_step_deg));
  a.curves.reserve(meridians);
  for (int i = 0; i < meridians; ++i)
    a.curves.push_back(analyse_meridian(model, hull, i * settings.azimuth_step_deg,
                                        settings.tilt_step_deg, bottom.vertex));
  for (const TiltCurve& c : a.curves) {
    if (c.righting_tilt_deg < a.min_righting_tilt_deg || &c == &a.curves.front()) {
      a.min_righting_tilt_deg = c.righting_tilt_deg;
      a.min_righting_azimuth_deg = c.azimuth_deg;
    }
    if (c.leaves_base_deg < a.min_leaves_base_deg || &c == &a.curves.front()) {
      a.min_leaves_base_deg = c.leaves_base_deg;
      a.min_leaves_base_azimuth_deg = c.azimuth_deg;
      a.min_leaves_base_to = c.leaves_to;
    }
    if (c.barrier_mj < a.min_barrier_mj || &c == &a.curves.front()) {
      a.min_barrier_mj = c.barrier_mj;
      a.min_barrier_azimuth_deg = c.azimuth_deg;
    }
  }

  std::uint32_t hint = bottom.vertex;
  auto h = [&](const Vec2& t) {
    const double tilt = std::min(t.norm(), std::numbers::pi);
    const Support s = support(hull, down_direction(tilt, std::atan2(t.y(), t.x())), cm, hint);
    hint = s.vertex;
    return s.value;
  };
  const Vec2 rest = descend_from_upright(h, 0.5 * kDeg);
  a.rest_tilt_deg = std::min(rest.norm(), std::numbers::pi) / kDeg;
  a.rest_azimuth_deg = std::fmod(std::atan2(rest.y(), rest.x()) / kDeg + 360.0, 360.0);
  a.rest_height_mm = h(rest);
  a.upright = a.rest_tilt_deg < settings.upright_limit_deg;
  return a;
}

}  // namespace rolypoly::analysis
