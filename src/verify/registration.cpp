#include "verify/registration.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <unordered_map>

#include "verify/part_sections.h"

namespace rolypoly::verify {
namespace {

constexpr double kSampleMm = 1.0;      // outer walls are sampled this often
constexpr double kIslandCellMm = 1.0;  // plan-view grid grouping them into objects
constexpr int kMaxLayers = 40;
constexpr std::size_t kMaxPointsPerLayer = 200;
constexpr double kSearchMm = 3.0;  // a point farther than this from the outline has no match

struct WallPoint {
  Vec2 xy;
  double z = 0;  // nozzle
  std::uint32_t object = 0;
};

// Turn about z and (in-plane) mirror: plate_xy = Rz(yaw) · F · toy_xy + t.
struct Pose {
  double yaw = 0;  // radians
  Vec2 t = Vec2::Zero();
  double scale = 1;
  double inset = 0;
};

Vec2 rotate(const Vec2& v, double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

struct FitLayer {
  Section section;           // toy frame, at the slicing height
  std::vector<Vec2> points;  // plate xy
};

struct FitStats {
  double cost = 1e300;  // rms of inliers plus a penalty per outlier
  double rms = 0, far_fraction = 1;
  std::size_t points = 0;
};

class Fitter {
 public:
  Fitter(const std::vector<FitLayer>& layers, bool flipped, double far_mm)
      : layers_(layers), fy_(flipped ? -1.0 : 1.0), far_mm_(far_mm) {}

  Vec2 to_toy(const Vec2& p, const Pose& pose) const {
    const Vec2 u = rotate(p - pose.t, -pose.yaw);
    return Vec2(u.x(), fy_ * u.y()) / pose.scale;
  }

  FitStats stats(const Pose& pose, std::size_t stride = 1) const {
    FitStats st;
    double s2 = 0;
    std::size_t n = 0, inliers = 0, far = 0;
    for (const FitLayer& l : layers_)
      for (std::size_t i = 0; i < l.points.size(); i += stride) {
        ++n;
        auto np = l.section.nearest(to_toy(l.points[i], pose), kSearchMm);
        const double r = np ? np->signed_distance + pose.inset : 1e300;
        if (std::abs(r) > far_mm_) {
          ++far;
          continue;
        }
        s2 += r * r;
        ++inliers;
      }
    st.points = n;
    if (n == 0) return st;
    st.far_fraction = static_cast<double>(far) / static_cast<double>(n);
    st.rms = inliers > 0 ? std::sqrt(s2 / static_cast<double>(inliers)) : far_mm_;
    st.cost = st.rms + 2.0 * far_mm_ * st.far_fraction;
    return st;
  }

  // Gauss–Newton with Huber weights on r = n·(q − c) + inset, q the point in the toy frame.
  Pose refine(Pose pose, bool fit_yaw, bool fit_scale, int iterations, std::size_t stride) const {
    for (int it = 0; it < iterations; ++it) {
      Eigen::Matrix<double, 5, 5> h = Eigen::Matrix<double, 5, 5>::Zero();
      Eigen::Matrix<double, 5, 1> g = Eigen::Matrix<double, 5, 1>::Zero();
      const double cut = it < 2 ? kSearchMm : 1.5;
      std::size_t used = 0;
      for (const FitLayer& l : layers_)
        for (std::size_t i = 0; i < l.points.size(); i += stride) {
          const Vec2 u = rotate(l.points[i] - pose.t, -pose.yaw);
          const Vec2 q = Vec2(u.x(), fy_ * u.y()) / pose.scale;
          auto np = l.section.nearest(q, kSearchMm);
          if (!np) continue;
          const Vec2& n = np->outward;
          const double r = n.dot(q - np->point) + pose.inset;
          if (std::abs(r) > cut) continue;
          const double w = std::abs(r) < 0.2 ? 1.0 : 0.2 / std::abs(r);
          // ∂q/∂yaw = −F·J·u / s, ∂q/∂t = −F·Rz(−yaw) / s, ∂q/∂s = −q / s.
          const Vec2 ju(-u.y(), u.x());
          const Vec2 dq_dyaw = -Vec2(ju.x(), fy_ * ju.y()) / pose.scale;
          const Vec2 fn(n.x(), fy_ * n.y());
          const Vec2 dr_dt = -rotate(fn, pose.yaw) / pose.scale;
          Eigen::Matrix<double, 5, 1> jac;
          jac << (fit_yaw ? n.dot(dq_dyaw) : 0.0), dr_dt.x(), dr_dt.y(),
              (fit_scale ? -n.dot(q) / pose.scale : 0.0), 1.0;
          h += w * jac * jac.transpose();
          g += w * jac * r;
          ++used;
        }
      if (used < 10) break;
      for (int k = 0; k < 5; ++k) h(k, k) += 1e-9 * (1.0 + h(k, k));
      if (!fit_yaw) h(0, 0) = 1.0, g(0) = 0.0;
      if (!fit_scale) h(3, 3) = 1.0, g(3) = 0.0;
      const Eigen::Matrix<double, 5, 1> step = h.ldlt().solve(-g);
      if (!step.allFinite()) break;
      // Limit a step to what the linearisation holds: 2 mm, 5°.
      const double len = std::max(step.segment<2>(1).norm() / 2.0, std::abs(step(0)) / 0.087);
      const double k = len > 1.0 ? 1.0 / len : 1.0;
      pose.yaw += k * step(0);
      pose.t += k * Vec2(step(1), step(2));
      pose.scale += k * step(3);
      pose.inset += k * step(4);
      if (std::abs(step(0)) * 50.0 < 1e-7 && step.segment<2>(1).norm() < 1e-7 &&
          std::abs(step(3)) * 50 < 1e-7)
        break;
    }
    return pose;
  }

 private:
  const std::vector<FitLayer>& layers_;
  double fy_;
  double far_mm_;
};

double yaw_of(const RigidTransform& m, bool flipped) {
  // R = Rz(yaw)·F: its first column is Rz(yaw)·x̂ either way.
  (void)flipped;
  return std::atan2(m.rotation(1, 0), m.rotation(0, 0));
}

double wrap_deg(double deg) {
  double d = std::fmod(deg, 360.0);
  if (d < 0) d += 360.0;
  return d;
}

// Outer-wall samples of the whole toolpath, with the object label open.
std::vector<WallPoint> outer_wall_points(const gcode::Toolpath& path) {
  std::vector<WallPoint> out;
  out.reserve(path.moves.size() / 4);
  std::size_t run = 0;
  for (std::size_t i = 0; i < path.moves.size(); ++i) {
    while (run + 1 < path.runs.size() && path.runs[run + 1].first <= i) ++run;
    const gcode::ToolMove& m = path.moves[i];
    if (m.kind != gcode::MoveKind::kDeposit) continue;
    const gcode::LabelRun& r = path.runs[run];
    if (!path.feature_outer_wall[r.feature]) continue;
    const Vec2 a(m.x0, m.y0), b(m.x1, m.y1);
    const double len = (b - a).norm();
    if (len <= 0) continue;
    const int n = std::max(1, static_cast<int>(std::ceil(len / kSampleMm)));
    for (int k = 0; k < n; ++k) out.push_back({a + (b - a) * ((k + 0.5) / n), m.z, r.object});
  }
  return out;
}

// Connected groups in plan view (8-connected cells), largest first.
// Cell (i, j) → its index in order of first appearance: a dense table over the points' box
// (a bed is a few hundred millimetres), a hash map for a box too large for one.
class CellIndex {
 public:
  explicit CellIndex(const std::vector<WallPoint>& pts) {
    if (pts.empty()) return;
    Vec2 lo = pts.front().xy, hi = lo;
    for (const WallPoint& p : pts) lo = lo.cwiseMin(p.xy), hi = hi.cwiseMax(p.xy);
    i0_ = cell(lo.x()) - 1, j0_ = cell(lo.y()) - 1;
    const long long ni = cell(hi.x()) + 2 - i0_, nj = cell(hi.y()) + 2 - j0_;
    if (ni * nj <= kMaxDenseCells) {
      ni_ = ni, nj_ = nj;
      dense_.assign(static_cast<std::size_t>(ni * nj), kNone);
    }
  }
  static long long cell(double mm) {
    return static_cast<long long>(std::floor(mm / kIslandCellMm));
  }
  // The index of (i, j), adding it as `fresh` when new.
  std::uint32_t emplace(long long i, long long j, std::uint32_t fresh) {
    if (!dense_.empty()) {
      std::uint32_t& slot = dense_[offset(i, j)];
      if (slot == kNone) slot = fresh;
      return slot;
    }
    return sparse_.emplace(key(i, j), fresh).first->second;
  }
  std::uint32_t find(long long i, long long j) const {
    if (!dense_.empty()) {
      if (i < i0_ || j < j0_ || i >= i0_ + ni_ || j >= j0_ + nj_) return kNone;
      return dense_[offset(i, j)];
    }
    auto it = sparse_.find(key(i, j));
    return it == sparse_.end() ? kNone : it->second;
  }
  static constexpr std::uint32_t kNone = ~std::uint32_t{0};

 private:
  static constexpr long long kMaxDenseCells = 1 << 22;
  static long long key(long long i, long long j) { return (i << 32) ^ (j & 0xffffffffLL); }
  std::size_t offset(long long i, long long j) const {
    return static_cast<std::size_t>((j - j0_) * ni_ + (i - i0_));
  }
  long long i0_ = 0, j0_ = 0, ni_ = 0, nj_ = 0;
  std::vector<std::uint32_t> dense_;
  std::unordered_map<long long, std::uint32_t> sparse_;
};

std::vector<std::vector<WallPoint>> objects_in_plan(const std::vector<WallPoint>& pts) {
  CellIndex cell_index(pts);
  std::vector<std::pair<long long, long long>> cells;
  std::vector<std::uint32_t> point_cell(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const long long i = CellIndex::cell(pts[k].xy.x()), j = CellIndex::cell(pts[k].xy.y());
    const std::uint32_t c = cell_index.emplace(i, j, static_cast<std::uint32_t>(cells.size()));
    if (c == cells.size()) cells.emplace_back(i, j);
    point_cell[k] = c;
  }
  std::vector<int> group(cells.size(), -1);
  int groups = 0;
  std::vector<std::uint32_t> stack;
  for (std::uint32_t s = 0; s < cells.size(); ++s) {
    if (group[s] >= 0) continue;
    group[s] = groups;
    stack.assign(1, s);
    while (!stack.empty()) {
      const auto [i, j] = cells[stack.back()];
      stack.pop_back();
      for (long long di = -1; di <= 1; ++di)
        for (long long dj = -1; dj <= 1; ++dj) {
          const std::uint32_t c = cell_index.find(i + di, j + dj);
          if (c != CellIndex::kNone && group[c] < 0) {
            group[c] = groups;
            stack.push_back(c);
          }
        }
    }
    ++groups;
  }
  std::vector<std::vector<WallPoint>> out(static_cast<std::size_t>(groups));
  for (std::size_t k = 0; k < pts.size(); ++k)
    out[static_cast<std::size_t>(group[point_cell[k]])].push_back(pts[k]);
  std::sort(out.begin(), out.end(),
            [](const auto& a, const auto& b) { return a.size() > b.size(); });
  return out;
}

struct Candidate {
  Pose pose;
  FitStats stats;
  std::size_t object = 0;  // index into the plan-view objects
  std::size_t layers = 0;
  bool yaw_observed = true;
};

double z_offset(const mesh::TriangleMesh& m, bool flipped) {
  double lo = 1e300;
  for (const Vec3& v : m.vertices) lo = std::min(lo, flipped ? -v.z() : v.z());
  return -lo;
}

// The layers of one printed object usable for the fit: above its first two, away from the
// mesh's top and bottom, evenly spread.
std::vector<FitLayer> fit_layers(const std::vector<WallPoint>& pts, const gcode::LayerTable& layers,
                                 const MeshSlicer& slicer, bool flipped, double z_off) {
  std::map<std::size_t, std::vector<Vec2>> by_layer;
  for (const WallPoint& p : pts) by_layer[layers.index_of(p.z)].push_back(p.xy);
  std::vector<std::pair<std::size_t, double>> usable;
  std::size_t seen = 0;
  for (const auto& [index, xy] : by_layer) {
    if (seen++ < 2 || xy.size() < 8) continue;
    const double slice = layers.z(index) - 0.5 * layers.height_at(index);
    const double toy_z = flipped ? z_off - slice : slice - z_off;
    if (toy_z > slicer.min_z() + 0.2 && toy_z < slicer.max_z() - 0.2)
      usable.emplace_back(index, toy_z);
  }
  std::vector<FitLayer> out;
  const std::size_t take = std::min<std::size_t>(kMaxLayers, usable.size());
  for (std::size_t k = 0; k < take; ++k) {
    const auto& [index, toy_z] = usable[k * usable.size() / take];
    Section section(slicer.cut(toy_z), 0.1);
    if (section.empty()) continue;
    const std::vector<Vec2>& xy = by_layer[index];
    const std::size_t n = std::min(kMaxPointsPerLayer, xy.size());
    std::vector<Vec2> chosen;
    for (std::size_t i = 0; i < n; ++i) chosen.push_back(xy[i * xy.size() / n]);
    out.push_back({std::move(section), std::move(chosen)});
  }
  return out;
}

// Points the coarse search (yaw scan from every start) and the refinement that follows it fit;
// the best pose is then polished on every point (docs/gcode_attribution.md, Registration).
constexpr std::size_t kCoarsePoints = 500;
constexpr std::size_t kRefinePoints = 2500;
constexpr double kHopelessFarFraction = 0.5;

std::size_t stride_for(std::size_t points, std::size_t wanted) {
  return std::max<std::size_t>(1, points / wanted);
}

// The object's best pose from every start, refined on a subsample: its stats are the
// subsample's until polish().
Candidate fit_object(const std::vector<FitLayer>& layers, const PartToFind& part, double far_mm,
                     std::size_t object) {
  Candidate best;
  best.object = object;
  best.layers = layers.size();
  if (layers.empty()) return best;
  const Fitter fitter(layers, part.flipped, far_mm);
  // Centroids: the walls' (plate) and the outlines' (toy), weighted alike.
  Vec2 q = Vec2::Zero(), c = Vec2::Zero();
  std::size_t n = 0;
  for (const FitLayer& l : layers) {
    for (const Vec2& p : l.points) q += p;
    c += static_cast<double>(l.points.size()) * l.section.contour_centroid();
    n += l.points.size();
  }
  q /= static_cast<double>(n);
  c /= static_cast<double>(n);
  const double fy = part.flipped ? -1.0 : 1.0;
  auto centred = [&](double yaw) {
    Pose p;
    p.yaw = yaw;
    p.t = q - rotate(Vec2(c.x(), fy * c.y()), yaw);
    return p;
  };
  std::vector<Pose> starts;
  if (part.first_guess) {
    Pose g;
    g.yaw = yaw_of(*part.first_guess, part.flipped);
    g.t = part.first_guess->translation_mm.head<2>();
    starts.push_back(g);
    starts.push_back(centred(g.yaw));
  }
  if (!part.axisymmetric) {
    for (int k = 0; k < 24; ++k) starts.push_back(centred(k * std::numbers::pi / 12));
  } else if (starts.empty()) {
    starts.push_back(centred(0.0));
  }
  const std::size_t coarse_stride = stride_for(n, kCoarsePoints);
  double best_cost = 1e300;
  Pose best_pose;
  for (const Pose& s : starts) {
    const Pose p = fitter.refine(s, !part.axisymmetric, false, 8, coarse_stride);
    const FitStats st = fitter.stats(p, coarse_stride);
    if (st.cost < best_cost) best_cost = st.cost, best_pose = p;
    // The design's own placement, unmoved: no need to search further.
    if (part.first_guess && &s == &starts.front() && st.far_fraction < 0.03 && st.rms < 0.1) break;
  }
  best.yaw_observed = !part.axisymmetric;
  const std::size_t refine_stride = stride_for(n, kRefinePoints);
  best.pose = best_pose;
  best.stats = fitter.stats(best_pose, coarse_stride);
  // Most of the walls far from the mesh from the best start: another object, left as it is
  // (polish() refines it should no object fit).
  if (best.stats.far_fraction > kHopelessFarFraction) return best;
  best.pose = fitter.refine(best_pose, !part.axisymmetric, false, 60, refine_stride);
  best.stats = fitter.stats(best.pose, refine_stride);
  return best;
}

// The candidate's pose refined on every point of its layers, and its stats on them.
void polish(Candidate& c, const std::vector<FitLayer>& layers, const PartToFind& part,
            double far_mm) {
  if (layers.empty()) return;
  const Fitter fitter(layers, part.flipped, far_mm);
  c.pose = fitter.refine(c.pose, !part.axisymmetric, false, 60, 1);
  c.stats = fitter.stats(c.pose);
}

std::string percent(double f) { return fmt::format("{:.0f} %", 100.0 * f); }

}  // namespace

Result<std::vector<PartFit>> register_parts(const gcode::Toolpath& path,
                                            const gcode::LayerTable& layers,
                                            const std::vector<PartToFind>& parts,
                                            const RegistrationOptions& options) {
  const std::vector<WallPoint> walls = outer_wall_points(path);
  if (walls.empty())
    return make_error(ErrorCode::kInvalidArgument,
                      "the G-code has no outer walls labelled as such (;TYPE:External perimeter, "
                      ";TYPE:WALL-OUTER, ; FEATURE: Outer wall): verify finds the parts by their "
                      "outer walls; slice with PrusaSlicer, OrcaSlicer or Cura, which label them");
  std::vector<std::vector<WallPoint>> objects = objects_in_plan(walls);
  // Specks (a few stray samples) are no object.
  while (!objects.empty() && objects.back().size() < std::max<std::size_t>(20, walls.size() / 200))
    objects.pop_back();
  if (objects.size() > 8) objects.resize(8);

  std::vector<PartFit> fits;
  std::set<std::size_t> taken;
  for (const PartToFind& wanted : parts) {
    const MeshSlicer slicer(*wanted.mesh);
    PartToFind part = wanted;
    double z_off = 0;
    Candidate best;
    bool found = false;
    Candidate closest;  // the best rejected, for the message
    bool any = false;
    for (int way = 0; way < (wanted.either_way_up ? 2 : 1) && !found; ++way) {
      part.flipped = way == 0 ? wanted.flipped : !wanted.flipped;
      if (way == 1) part.first_guess.reset();
      z_off = z_offset(*part.mesh, part.flipped);
      auto fits_well = [&](const Candidate& c) {
        return c.stats.far_fraction <= options.max_far_fraction &&
               c.stats.rms <= options.max_rms_mm;
      };
      // Every object fitted on a subsample; those that fit there (all of them when none
      // does, for the closest's figures) polished on every point and judged on them.
      std::vector<std::pair<Candidate, std::vector<FitLayer>>> fitted;
      for (std::size_t o = 0; o < objects.size(); ++o) {
        if (taken.count(o)) continue;
        std::vector<FitLayer> fl = fit_layers(objects[o], layers, slicer, part.flipped, z_off);
        if (fl.empty()) continue;
        Candidate c = fit_object(fl, part, options.far_mm, o);
        fitted.emplace_back(std::move(c), std::move(fl));
      }
      const bool any_fits_roughly = std::any_of(fitted.begin(), fitted.end(),
                                                [&](const auto& f) { return fits_well(f.first); });
      for (auto& [c, fl] : fitted) {
        if (any_fits_roughly && !fits_well(c)) continue;
        polish(c, fl, part, options.far_mm);
        if (way == 0 && (!any || c.stats.cost < closest.stats.cost)) closest = c, any = true;
        if (fits_well(c) && (!found || c.stats.cost < best.stats.cost)) best = c, found = true;
      }
    }
    if (!found) {
      part = wanted;
      z_off = z_offset(*part.mesh, part.flipped);
      if (!any)
        return make_error(ErrorCode::kInvalidArgument,
                          fmt::format("{} ({}) is not in the G-code: no printed object spans its "
                                      "heights; slice the design's toy.3mf, which holds both parts",
                                      part.name, part.mesh_file));
      // Another size? Refit the closest with a free scale.
      const MeshSlicer& sl = slicer;
      const std::vector<FitLayer> fl =
          fit_layers(objects[closest.object], layers, sl, part.flipped, z_off);
      const Fitter fitter(fl, part.flipped, options.far_mm);
      const Pose scaled = fitter.refine(closest.pose, !part.axisymmetric, true, 60, 1);
      const FitStats ss = fitter.stats(scaled);
      if (ss.far_fraction <= options.max_far_fraction && std::abs(scaled.scale - 1.0) > 0.01)
        return make_error(
            ErrorCode::kInvalidArgument,
            fmt::format("{}'s outline matches {} scaled by {:.3f}: the G-code prints the design at "
                        "another size; slice toy.3mf at 100 %",
                        part.name, part.mesh_file, scaled.scale));
      return make_error(
          ErrorCode::kInvalidArgument,
          fmt::format("{}'s outline does not match {}: {} of its perimeters lie more than {:.1f} "
                      "mm from the mesh (rms {:.2f} mm of the rest; best of {} printed objects): "
                      "the G-code does not print this design",
                      part.name, part.mesh_file, percent(closest.stats.far_fraction),
                      options.far_mm, closest.stats.rms, objects.size()));
    }
    taken.insert(best.object);
    PartFit fit;
    const Mat3 f = part.flipped ? Mat3(Vec3(1, -1, -1).asDiagonal()) : Mat3::Identity();
    const Mat3 rz = Eigen::AngleAxisd(best.pose.yaw, Vec3::UnitZ()).toRotationMatrix();
    fit.toy_to_plate.rotation = rz * f;
    fit.toy_to_plate.translation_mm = Vec3(best.pose.t.x(), best.pose.t.y(), z_off);
    fit.yaw_deg = wrap_deg(best.pose.yaw * 180.0 / std::numbers::pi);
    fit.rms_mm = best.stats.rms;
    fit.wall_inset_mm = best.pose.inset;
    fit.far_fraction = best.stats.far_fraction;
    fit.points = best.stats.points;
    fit.layers = best.layers;
    fit.yaw_observed = best.yaw_observed;
    fit.flipped = part.flipped;
    std::set<std::uint32_t> labels;
    for (const WallPoint& w : objects[best.object]) labels.insert(w.object);
    for (std::uint32_t l : labels)
      if (!path.objects[l].empty()) fit.object_labels.push_back(path.objects[l]);
    if (part.first_guess) {
      fit.moved_from_guess_mm =
          (fit.toy_to_plate.translation_mm - part.first_guess->translation_mm).head<2>().norm();
      double d = fit.yaw_deg -
                 wrap_deg(yaw_of(*part.first_guess, part.flipped) * 180.0 / std::numbers::pi);
      d = std::fmod(d + 540.0, 360.0) - 180.0;
      fit.turned_from_guess_deg = d;
    }
    fits.push_back(std::move(fit));
  }
  return fits;
}

}  // namespace rolypoly::verify
