#include "verify/attribution.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>
#include <unordered_map>

#include "verify/part_sections.h"

namespace rolypoly::verify {
namespace {

// Moments of pieces (uniform rods: ∫p pᵀ dV = V (m mᵀ + d dᵀ / 12)), summed raw and turned into
// FeatureTotals once at the end.
struct Sums {
  double v = 0, fx = 0, fy = 0, fz = 0, xx = 0, yy = 0, zz = 0, xy = 0, xz = 0, yz = 0;
  double filament = 0, path = 0;
  std::size_t moves = 0;

  // A rod of `pieces` pieces: midpoint m, end-to-end vector d.
  void add(const Vec3& m, const Vec3& d, double vol, double fil, std::size_t pieces = 1) {
    const double k = vol / 12.0;
    v += vol;
    fx += vol * m.x(), fy += vol * m.y(), fz += vol * m.z();
    xx += vol * m.x() * m.x() + k * d.x() * d.x();
    yy += vol * m.y() * m.y() + k * d.y() * d.y();
    zz += vol * m.z() * m.z() + k * d.z() * d.z();
    xy += vol * m.x() * m.y() + k * d.x() * d.y();
    xz += vol * m.x() * m.z() + k * d.x() * d.z();
    yz += vol * m.y() * m.z() + k * d.y() * d.z();
    filament += fil;
    path += d.norm();
    moves += pieces;
  }
  Sums& operator+=(const Sums& o) {
    v += o.v, fx += o.fx, fy += o.fy, fz += o.fz, xx += o.xx, yy += o.yy, zz += o.zz;
    xy += o.xy, xz += o.xz, yz += o.yz, filament += o.filament, path += o.path, moves += o.moves;
    return *this;
  }
  gcode::FeatureTotals totals() const {
    gcode::FeatureTotals t;
    t.volume.zeroth = v;
    t.volume.first = Vec3(fx, fy, fz);
    t.volume.second << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    t.filament_mm = filament;
    t.path_mm = path;
    t.moves = moves;
    return t;
  }
};

using ClassSums = std::array<Sums, gcode::kFeatureClassCount>;

// One part: its mesh cut at the layers the nozzle visits, a few layers kept at a time.
class PartLookup {
 public:
  PartLookup(const PlacedPart& part, const MeshSlicer& slicer, double tolerance_mm)
      : part_(part), slicer_(slicer), tol_(tolerance_mm) {
    const mesh::BoundingBox b = mesh::bounding_box(*part.mesh);
    lo_ = Vec2(1e300, 1e300), hi_ = Vec2(-1e300, -1e300);
    for (int k = 0; k < 8; ++k) {
      const Vec3 c((k & 1) ? b.max.x() : b.min.x(), (k & 2) ? b.max.y() : b.min.y(),
                   (k & 4) ? b.max.z() : b.min.z());
      const Vec3 p = part.toy_to_plate.apply(c);
      lo_ = lo_.cwiseMin(p.head<2>()), hi_ = hi_.cwiseMax(p.head<2>());
    }
    lo_ -= Vec2::Constant(1.0), hi_ += Vec2::Constant(1.0);
  }

  bool near(const Vec3& plate) const {
    return plate.x() >= lo_.x() && plate.y() >= lo_.y() && plate.x() <= hi_.x() &&
           plate.y() <= hi_.y();
  }

  // Whether the plate point (at the bead's height, layer `layer`) is on the part; its toy
  // coordinates in `toy`.
  bool holds(const Vec3& plate, std::size_t layer, Vec3* toy) {
    if (!near(plate)) return false;
    *toy = part_.toy_to_plate.apply_inverse(plate);
    if (toy->z() <= slicer_.min_z() || toy->z() >= slicer_.max_z()) return false;
    return section(layer, toy->z()).contains(toy->head<2>(), tol_);
  }

  // Whether the whole segment (plate, one layer) is surely on the part.
  bool holds_all(const Vec3& a, const Vec3& b, std::size_t layer, Vec3* ta, Vec3* tb) {
    if (!near(a) || !near(b)) return false;
    *ta = part_.toy_to_plate.apply_inverse(a);
    *tb = part_.toy_to_plate.apply_inverse(b);
    if (ta->z() <= slicer_.min_z() || ta->z() >= slicer_.max_z()) return false;
    return section(layer, ta->z()).surely_holds(ta->head<2>(), tb->head<2>());
  }

 private:
  const Section& section(std::size_t layer, double toy_z) {
    auto it = cache_.find(layer);
    if (it != cache_.end()) return *it->second;
    if (cache_.size() >= 16) cache_.clear();
    auto s = std::make_unique<Section>(slicer_.cut(toy_z), 0.3, /*with_nearest=*/false);
    return *cache_.emplace(layer, std::move(s)).first->second;
  }

  const PlacedPart& part_;
  const MeshSlicer& slicer_;
  double tol_;
  Vec2 lo_, hi_;
  std::unordered_map<std::size_t, std::unique_ptr<Section>> cache_;
};

struct PartSums {
  ClassSums by_class{};
  std::vector<ClassSums> by_region;
  ClassSums outside_regions{};
  double retracted = 0, unretracted = 0, outer_wall = 0;
  std::size_t retracts = 0, unretracts = 0;
  std::map<std::uint32_t, double> by_object;  // object label index
  std::map<long, double> by_layer_height_um;
  double lowest = 1e300, highest = -1e300;
};

// The attribution of a range of moves, on one thread.
class Worker {
 public:
  Worker(const gcode::Toolpath& path, const gcode::LayerTable& layers,
         const std::vector<PlacedPart>& parts, const std::vector<MeshSlicer>& slicers,
         const AttributionOptions& options)
      : sums_(parts.size()), path_(path), layers_(layers), parts_(parts), options_(options) {
    for (std::size_t p = 0; p < parts.size(); ++p) {
      lookups_.push_back(std::make_unique<PartLookup>(parts[p], slicers[p], options.tolerance_mm));
      sums_[p].by_region.resize(static_cast<std::size_t>(std::max(0, parts[p].regions)));
    }
  }

  void run(std::size_t first, std::size_t last) {
    std::size_t run = 0;
    while (run + 1 < path_.runs.size() && path_.runs[run + 1].first <= first) ++run;
    for (std::size_t i = first; i < last; ++i) {
      while (run + 1 < path_.runs.size() && path_.runs[run + 1].first <= i) ++run;
      move(path_.moves[i], path_.runs[run]);
    }
  }

  std::vector<PartSums> sums_;
  ClassSums excluded_{};
  std::map<std::uint32_t, double> excluded_by_feature_;
  double excluded_retracted_ = 0, excluded_unretracted_ = 0;
  std::size_t pieces_ = 0;

 private:
  double volume_of(double e, bool vol) const {
    return vol || options_.linear_is_volumetric ? e : e * options_.filament_area_mm2;
  }
  double filament_of(double e, bool vol) const {
    const double area = options_.filament_area_mm2;
    if (vol || options_.linear_is_volumetric) return area > 0 ? e / area : 0.0;
    return e;
  }
  int part_at(const Vec3& plate, std::size_t layer, Vec3* toy) {
    for (std::size_t p = 0; p < lookups_.size(); ++p)
      if (lookups_[p]->holds(plate, layer, toy)) return static_cast<int>(p);
    return -1;
  }

  // The region of a toy-frame point of part p: kNoRegions when the part has none.
  static constexpr int kNoRegions = std::numeric_limits<int>::min();
  int region_at(std::size_t p, const Vec3& toy) const {
    const PlacedPart& part = parts_[p];
    return part.region_of ? part.region_of(toy) : kNoRegions;
  }

  // Consecutive pieces of a deposit on part p in one region (toy frame: the run's midpoint and
  // end-to-end vector), added as one rod: the pieces' moments sum to the rod's.
  void on_part(std::size_t p, const gcode::LabelRun& labels, std::size_t cls, bool outer,
               long height_um, const Vec3& toy, const Vec3& d_toy, double v, double f,
               std::size_t pieces, int region) {
    PartSums& ps = sums_[p];
    const PlacedPart& part = parts_[p];
    ps.by_class[cls].add(toy, d_toy, v, f, pieces);
    if (region != kNoRegions) {
      if (region >= 0 && region < part.regions)
        ps.by_region[static_cast<std::size_t>(region)][cls].add(toy, d_toy, v, f, pieces);
      else
        ps.outside_regions[cls].add(toy, d_toy, v, f, pieces);
    }
    ps.by_object[labels.object] += v;
    ps.by_layer_height_um[height_um] += v;
    if (outer) ps.outer_wall += v;
    ps.lowest = std::min(ps.lowest, toy.z());
    ps.highest = std::max(ps.highest, toy.z());
  }

  void move(const gcode::ToolMove& m, const gcode::LabelRun& labels) {
    const std::size_t layer = layers_.index_of(m.z);
    const double bead_z = m.z - 0.5 * layers_.height_at(layer);
    const bool vol = (m.flags & gcode::ToolMove::kVolumetric) != 0;
    if (m.kind != gcode::MoveKind::kDeposit) {
      const Vec3 at(0.5 * (m.x0 + m.x1), 0.5 * (m.y0 + m.y1), bead_z);
      Vec3 toy;
      const int p = part_at(at, layer, &toy);
      const double f = filament_of(m.e, vol);
      const bool retract = m.kind == gcode::MoveKind::kRetract;
      if (p < 0) {
        (retract ? excluded_retracted_ : excluded_unretracted_) += f;
      } else {
        PartSums& ps = sums_[static_cast<std::size_t>(p)];
        (retract ? ps.retracted : ps.unretracted) += f;
        ++(retract ? ps.retracts : ps.unretracts);
      }
      return;
    }
    const auto cls = static_cast<std::size_t>(path_.feature_class[labels.feature]);
    const bool outer = path_.feature_outer_wall[labels.feature];
    const long height_um = std::lround(layers_.height_at(layer) * 1000.0);
    const Vec3 a(m.x0, m.y0, bead_z), b(m.x1, m.y1, bead_z);
    const Vec3 d = b - a;
    const double len = d.norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / options_.piece_mm)));
    const double v = volume_of(m.e, vol) / n, f = filament_of(m.e, vol) / n;
    pieces_ += static_cast<std::size_t>(n);
    // Pieces [first, k) of the move, on part `part` (−1: none) in `region`; from a to b in the
    // frame given.
    int part = -1, region = kNoRegions, first = 0;
    auto add_run = [&](int k, const Vec3& from, const Vec3& to, bool toy_frame) {
      const auto pieces = static_cast<std::size_t>(k - first);
      const double share = static_cast<double>(k - first) / n;
      const Vec3 span = (to - from) * share;
      const Vec3 mid = from + (to - from) * ((first + 0.5 * (k - first)) / n);
      const double rv = v * static_cast<double>(pieces), rf = f * static_cast<double>(pieces);
      if (part < 0) {
        excluded_[cls].add(mid, span, rv, rf, pieces);
        excluded_by_feature_[labels.feature] += rv;
        return;
      }
      const auto p = static_cast<std::size_t>(part);
      const RigidTransform& placed = parts_[p].toy_to_plate;
      const Vec3 toy = toy_frame ? mid : placed.apply_inverse(mid);
      const Vec3 d_toy = toy_frame ? span : Vec3(placed.rotation.transpose() * span);
      on_part(p, labels, cls, outer, height_um, toy, d_toy, rv, rf, pieces, region);
    };
    // Most deposits lie well inside one part: no piece needs its own test, only its region.
    for (std::size_t p = 0; p < lookups_.size(); ++p) {
      Vec3 ta, tb;
      if (!lookups_[p]->holds_all(a, b, layer, &ta, &tb)) continue;
      part = static_cast<int>(p);
      for (int k = 0; k < n; ++k) {
        const int r = region_at(p, ta + (tb - ta) * ((k + 0.5) / n));
        if (k > 0 && r != region) add_run(k, ta, tb, true), first = k;
        region = r;
      }
      add_run(n, ta, tb, true);
      return;
    }
    for (int k = 0; k < n; ++k) {
      Vec3 toy;
      const int p = part_at(a + d * ((k + 0.5) / n), layer, &toy);
      const int r = p < 0 ? kNoRegions : region_at(static_cast<std::size_t>(p), toy);
      if (k > 0 && (p != part || r != region)) add_run(k, a, b, false), first = k;
      part = p, region = r;
    }
    add_run(n, a, b, false);
  }

  const gcode::Toolpath& path_;
  const gcode::LayerTable& layers_;
  const std::vector<PlacedPart>& parts_;
  const AttributionOptions& options_;
  std::vector<std::unique_ptr<PartLookup>> lookups_;
};

void add_into(ClassSums& into, const ClassSums& from) {
  for (std::size_t c = 0; c < into.size(); ++c) into[c] += from[c];
}

gcode::ClassTotals totals(const ClassSums& s) {
  gcode::ClassTotals t;
  for (std::size_t c = 0; c < s.size(); ++c) t[c] = s[c].totals();
  return t;
}

}  // namespace

Attribution attribute_toolpath(const gcode::Toolpath& path, const gcode::LayerTable& layers,
                               const std::vector<PlacedPart>& parts,
                               const AttributionOptions& options) {
  std::vector<MeshSlicer> slicers;
  for (const PlacedPart& p : parts) slicers.emplace_back(*p.mesh);
  // Two halves of the moves on two threads (the reading is done: both cores are free).
  const std::size_t n = path.moves.size();
  const std::size_t half = n < 100000 ? n : n / 2;
  Worker first(path, layers, parts, slicers, options),
      second(path, layers, parts, slicers, options);
  std::thread other;
  if (half < n) other = std::thread([&] { second.run(half, n); });
  first.run(0, half);
  if (other.joinable()) other.join();

  Attribution out;
  out.parts.resize(parts.size());
  for (std::size_t p = 0; p < parts.size(); ++p) {
    PartSums& s = first.sums_[p];
    const PartSums& o = second.sums_[p];
    add_into(s.by_class, o.by_class);
    for (std::size_t r = 0; r < s.by_region.size(); ++r) add_into(s.by_region[r], o.by_region[r]);
    add_into(s.outside_regions, o.outside_regions);
    PartMaterial& pm = out.parts[p];
    pm.by_class = totals(s.by_class);
    for (const ClassSums& r : s.by_region) pm.by_region.push_back(totals(r));
    pm.outside_regions = totals(s.outside_regions);
    pm.retracted_mm = s.retracted + o.retracted;
    pm.unretracted_mm = s.unretracted + o.unretracted;
    pm.retracts = s.retracts + o.retracts;
    pm.unretracts = s.unretracts + o.unretracts;
    pm.outer_wall_mm3 = s.outer_wall + o.outer_wall;
    for (const PartSums* w : {static_cast<const PartSums*>(&s), &o}) {
      for (const auto& [object, v] : w->by_object)
        pm.volume_by_object_label_mm3[path.objects[object]] += v;
      for (const auto& [um, v] : w->by_layer_height_um) pm.volume_by_layer_height_um[um] += v;
    }
    const double lo = std::min(s.lowest, o.lowest), hi = std::max(s.highest, o.highest);
    pm.lowest_z_mm = lo <= hi ? lo : 0.0;
    pm.highest_z_mm = lo <= hi ? hi : 0.0;
  }
  add_into(first.excluded_, second.excluded_);
  out.excluded = totals(first.excluded_);
  for (const Worker* w : {&first, &second})
    for (const auto& [feature, v] : w->excluded_by_feature_)
      out.excluded_by_feature_mm3[path.features[feature]] += v;
  out.excluded_retracted_mm = first.excluded_retracted_ + second.excluded_retracted_;
  out.excluded_unretracted_mm = first.excluded_unretracted_ + second.excluded_unretracted_;
  out.pieces = first.pieces_ + second.pieces_;
  return out;
}

}  // namespace rolypoly::verify
