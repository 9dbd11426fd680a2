#include "verify/slicer_fit.h"

#include <fmt/format.h>

#include <cmath>
#include <map>

#include "design/infill_lp.h"
#include "design/upper_print_model.h"

namespace rolypoly::verify {
namespace {

// The design's sparse-infill interior per grid cell, toy frame: the same model and grid
// design_toy used (U's frame, lifted by the base height and U's shift).
std::vector<mass::Moments> cell_interiors(const design::Design& d,
                                          const design::DesignSettings& s) {
  const Vec3 to_toy(d.shift_mm.x(), d.shift_mm.y(), d.base.height_mm());
  mass::Grid grid_u = d.grid;
  grid_u.origin -= to_toy;
  std::vector<mass::Moments> cells =
      design::print_upper(d.upper.mesh, s, grid_u, d.lattice_mm).sparse;
  for (mass::Moments& m : cells) m = m.translated(to_toy);
  return cells;
}

}  // namespace

Result<SlicedCells> measure_sliced_cells(const std::filesystem::path& gcode,
                                         const record::DesignRecord& design,
                                         gcode::ReadOptions options) {
  const long cells = static_cast<long>(design.grid.size());
  const int elsewhere = static_cast<int>(cells), base = elsewhere + 1;
  if (!design.plate)
    return make_error(ErrorCode::kInvalidArgument,
                      "the design record has no plate entry to register the G-code");
  const RigidTransform upper_map = design.plate->upper.toy_to_plate;
  const RigidTransform base_map = design.plate->base.toy_to_plate;
  const PlateBox base_box = base_plate_box(design, base_map);
  const record::DesignRecord* dp = &design;
  options.max_regions = static_cast<std::size_t>(cells + 2);
  options.region_step_mm = 0.25;
  options.region_of = [=](const Vec3& p) {
    if (base_box.contains(p)) return base;
    const int c = upper_grid_cell(*dp, upper_map, p);
    return c < 0 ? elsewhere : c;
  };
  auto measured = gcode::measure_gcode(gcode, options);
  if (!measured) return measured.error();
  std::vector<gcode::ClassTotals> by_region = measured->by_region;
  by_region.resize(static_cast<std::size_t>(cells + 2));
  constexpr auto kSparse = static_cast<std::size_t>(gcode::FeatureClass::kSparseInfill);
  SlicedCells out;
  out.model.resize(static_cast<std::size_t>(cells));
  out.sparse.resize(static_cast<std::size_t>(cells));
  for (long c = 0; c < cells; ++c) {
    const gcode::ClassTotals& t = by_region[static_cast<std::size_t>(c)];
    out.model[static_cast<std::size_t>(c)] = plate_to_toy(gcode::model_sum(t).volume, upper_map);
    out.sparse[static_cast<std::size_t>(c)] = plate_to_toy(t[kSparse].volume, upper_map);
  }
  out.upper_elsewhere = plate_to_toy(
      gcode::model_sum(by_region[static_cast<std::size_t>(elsewhere)]).volume, upper_map);
  out.base =
      plate_to_toy(gcode::model_sum(by_region[static_cast<std::size_t>(base)]).volume, base_map);
  if (!(out.base.zeroth > 0))
    return make_error(ErrorCode::kInvalidArgument, "no material where the design's L is placed",
                      gcode.string());
  return out;
}

Result<RefitOutcome> refit_infill(design::Design& d, const design::DesignSettings& s,
                                  const SlicedCells& m) {
  // Measured volumes are the G-code's E: each part's filament density weighs them (its flow is
  // already in the E), U's for U and L's for L.
  const double rho = s.upper_material().density_g_cm3 / 1000.0;
  const double rho_l = s.lower_material().density_g_cm3 / 1000.0;
  const std::vector<mass::Moments> interior = cell_interiors(d, s);
  assert(interior.size() == m.model.size());

  // The slicer's interior against the design's, per density level: its sparse deposit over
  // fraction × the design's interior. Solid levels (printed as solid infill) take the ratio
  // of all sparse levels together.
  std::map<long, std::pair<double, double>> per_level;  // nominal ×10 → (Σ sparse, Σ φ·V)
  double all_sparse = 0.0, all_expected = 0.0;
  std::vector<long> level_of(interior.size(), -1);
  std::vector<bool> solid(interior.size(), false);
  for (const design::InfillLevel& level : d.levels) {
    const long key = std::lround(level.nominal_percent * 10.0);
    for (std::size_t c : level.cells) {
      level_of[c] = key;
      solid[c] = level.nominal_percent >= 99.95;
      if (solid[c]) continue;
      per_level[key].first += m.sparse[c].zeroth;
      per_level[key].second += level.fraction * interior[c].zeroth;
      all_sparse += m.sparse[c].zeroth;
      all_expected += level.fraction * interior[c].zeroth;
    }
  }
  const double k_all = all_expected > 0 && all_sparse > 0 ? all_sparse / all_expected : 1.0;

  design::InfillProblem problem;
  std::vector<std::size_t> cells;
  mass::Moments fixed = m.upper_elsewhere;
  for (std::size_t c = 0; c < interior.size(); ++c) {
    if (level_of[c] < 0 || interior[c].zeroth <= 0) {
      fixed += m.model[c];
      continue;
    }
    double k = k_all;
    if (!solid[c]) {
      const auto& [sparse, expected] = per_level[level_of[c]];
      if (expected > 0 && sparse > 0) k = sparse / expected;
    }
    const mass::Moments slope = k * interior[c];  // what the slicer fills at fraction 1
    fixed += m.model[c] - d.cell_fraction[c] * slope;
    problem.region_volumes.push_back(slope);
    cells.push_back(c);
  }
  problem.movable_fixed_mass = rho * fixed;
  // The weight in L's pocket is not in the G-code.
  const mass::Moments weight = design::weight_moments(d.pocket);
  problem.base_fixed_mass = rho_l * m.base + weight;
  problem.density_g_mm3 = rho;
  problem.min_fraction = s.density.fraction_for_nominal(s.min_infill_percent);
  problem.max_fraction = s.density.fraction_for_nominal(s.max_infill_percent);
  Result<design::InfillSolution> solution = design::solve_infill(problem);
  if (!solution) return solution.error();

  RefitOutcome out;
  out.reaches_axis = solution->shift_mm.norm() < 1e-9;
  // U may move on the base where nothing pins it (no peg): the least shift that puts the
  // as-sliced centre of mass on the axis, as design_toy does. With a peg, L's mesh would
  // have to change as well; the fractions are then the least-shift ones, and U stays.
  const Vec3 shift(solution->shift_mm.x(), solution->shift_mm.y(), 0.0);
  if (!out.reaches_axis && !d.upper.peg.present) {
    d.shift_mm += solution->shift_mm;
    for (Vec3& p : d.upper_toy.vertices) p += shift;
    d.grid.origin += shift;
    out.moved_mm = solution->shift_mm;
  }
  // The printed values, as design_toy makes them: nominal % to 0.1 %.
  std::map<long, design::InfillLevel> by_level;
  mass::Moments upper = fixed;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const std::size_t c = cells[i];
    const double nominal =
        std::round(s.density.nominal_for_fraction(solution->fractions[i]) * 10.0) / 10.0;
    const double printed = s.density.fraction_for_nominal(nominal);
    d.cell_fraction[c] = printed;
    upper += printed * problem.region_volumes[i];
    design::InfillLevel& level = by_level[std::lround(nominal * 10.0)];
    level.nominal_percent = nominal;
    level.fraction = printed;
    level.cells.push_back(c);
    // The interior as this slicer fills it: verify predicts each region's sparse deposit
    // from it, and after the fit that prediction is the slicer's.
    level.infill_volume_mm3 += problem.region_volumes[i].zeroth;
  }
  d.levels.clear();
  for (auto& [key, level] : by_level) {
    level.region = design::cells_mesh(d.grid, level.cells);
    d.levels.push_back(std::move(level));
  }
  if (out.moved_mm.norm() > 0) upper = upper.translated(shift);
  d.check =
      design::check_toy(rho * upper, rho_l * m.base + weight, d.base, d.upper.footprint_radius_mm);
  out.predicted_off_axis_mm = d.check.off_axis_mm;
  out.predicted_com_z_mm = d.check.whole.center_of_mass_mm.z();
  out.levels = d.levels.size();
  return out;
}

}  // namespace rolypoly::verify
