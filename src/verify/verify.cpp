#include "verify/verify.h"

#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace rolypoly::verify {
namespace {

gcode::FeatureTotals to_toy(gcode::FeatureTotals t, const RigidTransform& m) {
  t.volume = plate_to_toy(t.volume, m);
  return t;
}

void add_classes(gcode::ClassTotals& into, const gcode::ClassTotals& from) {
  for (std::size_t c = 0; c < gcode::kFeatureClassCount; ++c) into[c] += from[c];
}

// Occupied bins (model material) along one axis, for registration without a plate entry.
constexpr double kBinMm = 0.25;
constexpr double kBinLowMm = -100.0;
constexpr int kBins = 3200;  // −100 … 700 mm

int bin_of(double v) {
  const int b = static_cast<int>(std::floor((v - kBinLowMm) / kBinMm));
  return b < 0 || b >= kBins ? -1 : b;
}

struct Interval {
  double lo = 0.0, hi = 0.0;
};

// The occupied runs of bins, merged over gaps shorter than 3 mm.
std::vector<Interval> occupied_runs(const std::vector<gcode::ClassTotals>& by_bin, int offset) {
  std::vector<Interval> runs;
  int last = -1000000;
  for (int b = 0; b < kBins; ++b) {
    const std::size_t i = static_cast<std::size_t>(offset + b);
    if (i >= by_bin.size() || gcode::model_sum(by_bin[i]).volume.zeroth <= 0.0) continue;
    const double lo = kBinLowMm + b * kBinMm;
    if (!runs.empty() && (b - last) * kBinMm < 3.0) {
      runs.back().hi = lo + kBinMm;
    } else {
      runs.push_back({lo, lo + kBinMm});
    }
    last = b;
  }
  return runs;
}

}  // namespace

// Moments about the plate origin → moments about the toy origin, p_toy = Rᵀ(p − t).
mass::Moments plate_to_toy(const mass::Moments& plate, const RigidTransform& m) {
  mass::Moments shifted = plate.translated(-m.translation_mm);
  mass::Moments out;
  out.zeroth = shifted.zeroth;
  out.first = m.rotation.transpose() * shifted.first;
  out.second = m.rotation.transpose() * shifted.second * m.rotation;
  return out;
}

int upper_grid_cell(const record::DesignRecord& d, const RigidTransform& upper_to_plate,
                    const Vec3& plate_mm) {
  const Vec3 t = upper_to_plate.rotation.transpose() * (plate_mm - upper_to_plate.translation_mm);
  const Vec3 g = (t - d.grid.origin) / d.grid.cell_mm;
  const double i = std::floor(g.x()), j = std::floor(g.y()), k = std::floor(g.z());
  if (!(i >= 0 && j >= 0 && k >= 0 && i < d.grid.nx && j < d.grid.ny && k < d.grid.nz)) return -1;
  return static_cast<int>(i + d.grid.nx * (j + d.grid.ny * k));
}

PlateBox base_plate_box(const record::DesignRecord& design, const RigidTransform& base_to_plate) {
  const double r = design.base.shape.radius_mm, h = design.base.shape.height_mm();
  PlateBox box{Vec3::Constant(1e300), Vec3::Constant(-1e300)};
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 p((corner & 1) ? r : -r, (corner & 2) ? r : -r, (corner & 4) ? h : 0.0);
    const Vec3 q = base_to_plate.rotation * p + base_to_plate.translation_mm;
    box.min_mm = box.min_mm.cwiseMin(q);
    box.max_mm = box.max_mm.cwiseMax(q);
  }
  box.min_mm -= Vec3::Constant(2.0);
  box.max_mm += Vec3::Constant(2.0);
  return box;
}

Result<VerifyReport> verify_print(const std::filesystem::path& gcode_path,
                                  const record::DesignRecord& design, gcode::ReadOptions options,
                                  const ProgressFn& progress) {
  VerifyReport report;
  const bool has_plate = design.plate.has_value();
  RigidTransform upper_map = has_plate ? design.plate->upper.toy_to_plate : RigidTransform{};
  RigidTransform base_map = has_plate ? design.plate->base.toy_to_plate : RigidTransform{};
  const double h = design.base.shape.height_mm();
  if (has_plate) {
    report.registration = "design.json plate transform";
  } else {
    // Two passes over bins: x first, then y within each object's x range.
    report.registration = "bounds matching (design.json has no plate transform)";
    gcode::ReadOptions pass = options;
    pass.max_regions = 2 * kBins + 1;
    pass.region_of = [](const Vec3& p) { return bin_of(p.x()); };
    auto first = gcode::measure_gcode(gcode_path, pass);
    if (!first) return first.error();
    std::vector<Interval> xs = occupied_runs(first->by_region, 0);
    if (xs.size() != 2)
      return make_error(ErrorCode::kInvalidArgument,
                        fmt::format("the print has {} separate object(s) along x, not U and L side "
                                    "by side; give a design.json with a plate entry",
                                    xs.size()),
                        gcode_path.string());
    pass.region_of = [xs](const Vec3& p) {
      const int b = bin_of(p.y());
      if (b < 0) return -1;
      for (int o = 0; o < 2; ++o)
        if (p.x() >= xs[o].lo && p.x() < xs[o].hi) return o * kBins + b;
      return -1;
    };
    auto second = gcode::measure_gcode(gcode_path, pass);
    if (!second) return second.error();
    std::array<Interval, 2> ys;
    for (int o = 0; o < 2; ++o) {
      std::vector<Interval> runs = occupied_runs(second->by_region, o * kBins);
      if (runs.empty())
        return make_error(ErrorCode::kInvalidArgument, "an object without material");
      ys[o] = {runs.front().lo, runs.back().hi};
    }
    // L spans 2r × 2r; U is the other one.
    auto misfit = [&](int o) {
      return std::abs(xs[o].hi - xs[o].lo - 2 * design.base.shape.radius_mm) +
             std::abs(ys[o].hi - ys[o].lo - 2 * design.base.shape.radius_mm);
    };
    const int lo = misfit(0) <= misfit(1) ? 0 : 1, uo = 1 - lo;
    base_map.rotation = Vec3(1, -1, -1).asDiagonal();
    base_map.translation_mm = {(xs[lo].lo + xs[lo].hi) / 2, (ys[lo].lo + ys[lo].hi) / 2, h};
    upper_map.rotation = Mat3::Identity();
    const Vec3 umin = design.upper.bounds_min_mm, umax = design.upper.bounds_max_mm;
    upper_map.translation_mm = {(xs[uo].lo + xs[uo].hi - umin.x() - umax.x()) / 2,
                                (ys[uo].lo + ys[uo].hi - umin.y() - umax.y()) / 2, -h};
    report.notes.push_back(fmt::format(
        "registered by the printed bounds to {:.2f} mm: a sideways error of the centre of mass "
        "smaller than that is not seen",
        kBinMm));
  }

  // Region indices: 0..n−1 U's design levels, n: U outside every design cell, n + 1: L.
  const int n = static_cast<int>(design.regions.size());
  const long cells = static_cast<long>(design.grid.size());
  std::vector<int> level_of_cell(static_cast<std::size_t>(cells), -1);
  for (int l = 0; l < n; ++l)
    for (int c : design.regions[l].cells) level_of_cell[static_cast<std::size_t>(c)] = l;
  const PlateBox base_box = base_plate_box(design, base_map);
  const record::DesignRecord* dp = &design;
  options.max_regions = static_cast<std::size_t>(n + 2);
  options.region_of = [=, &level_of_cell](const Vec3& p) {
    if (base_box.contains(p)) return n + 1;
    const int c = upper_grid_cell(*dp, upper_map, p);
    if (c < 0) return n;
    const int l = level_of_cell[static_cast<std::size_t>(c)];
    return l < 0 ? n : l;
  };
  report.upper_to_plate = upper_map;
  report.base_to_plate = base_map;
  auto measured = gcode::measure_gcode(gcode_path, options, progress);
  if (!measured) return measured.error();
  report.extrusion = std::move(*measured);
  const gcode::ExtrusionReport& x = report.extrusion;
  std::vector<gcode::ClassTotals> by_region = x.by_region;
  by_region.resize(static_cast<std::size_t>(n + 2));
  for (int l = 0; l <= n; ++l) add_classes(report.upper.by_class, by_region[l]);
  report.base.by_class = by_region[n + 1];
  // Material outside both: the G-code's "no region" covers only points the classifier
  // gave −1, which it never does; everything not in L's box counts as U.
  report.unassigned = gcode::model_sum(x.outside_regions);
  report.upper.model = to_toy(gcode::model_sum(report.upper.by_class), upper_map);
  report.base.model = to_toy(gcode::model_sum(report.base.by_class), base_map);
  if (report.upper.model.volume.zeroth <= 0 || report.base.model.volume.zeroth <= 0)
    return make_error(ErrorCode::kInvalidArgument,
                      "the G-code has no material where the design's U or L is placed: is it "
                      "sliced from this design's toy.3mf with --dont-arrange?",
                      gcode_path.string());
  // Each part's E weighs at its own filament's density (the flow is already in the E values).
  const double upper_density = design.settings.material.density_g_cm3;
  const double base_density = design.settings.base_material.density_g_cm3;
  report.upper.mass = mass::mass_properties(report.upper.model.volume, upper_density);
  report.base.mass = mass::mass_properties(report.base.model.volume, base_density);
  constexpr auto kSparse = static_cast<std::size_t>(gcode::FeatureClass::kSparseInfill);
  constexpr auto kSolid = static_cast<std::size_t>(gcode::FeatureClass::kSolidInfill);
  for (int l = 0; l < n; ++l) {
    const record::RegionRecord& d = design.regions[l];
    // Slicers print 100 % as solid infill.
    double deposited = by_region[l][kSparse].volume.zeroth;
    if (d.nominal_percent >= 99.95) deposited += by_region[l][kSolid].volume.zeroth;
    report.regions.push_back({d.nominal_percent, d.fraction * d.infill_volume_mm3, deposited});
  }
  report.upper_sparse_outside_regions_mm3 = by_region[n][kSparse].volume.zeroth;
  const double g_per_mm3 = design.settings.material.density_g_cm3 / 1000.0;
  // A weight in L's pocket is not in the G-code: its moments join the printed base's.
  const mass::Moments weight = design::weight_moments(design.weight_pocket);
  if (design.weight_pocket)
    report.notes.push_back(
        fmt::format("the weight in L's pocket ({}, {:.2f} g at toy z {:.2f} mm) is not in the "
                    "G-code: it is added "
                    "to the printed base's moments for the balance",
                    design.weight_pocket->weight.name, design.weight_pocket->weight.mass_g(),
                    design.weight_pocket->weight_center_z_mm()));
  report.check = design::check_toy(upper_density / 1000.0 * report.upper.model.volume,
                                   base_density / 1000.0 * report.base.model.volume + weight,
                                   design.base.shape, design.upper.footprint_radius_mm);
  return report;
}

}  // namespace rolypoly::verify
