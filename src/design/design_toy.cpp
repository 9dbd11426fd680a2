#include "design/design_toy.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <map>
#include <string_view>

#include <fmt/core.h>

#include "design/base_mesh.h"
#include "design/infill_lp.h"
#include "design/upper_print_model.h"
#include "mass/cell_moments.h"
#include "mass/mass_properties.h"

namespace rolypoly::design {
namespace {

constexpr std::string_view kShiftNotePrefix =
    "no infill puts the centre of mass on the axis: U is shifted";

struct Sizes {
  double lattice_mm;
  double cell_mm;
};

// Cells are a whole number of lattice steps: of layers for the layer model, so a cell's faces
// lie on layer boundaries, never on the heights where the slicer cuts the layers (their
// middles); of the 3D-shell model's lattice, so finer grids bin the very same samples.
Sizes choose_sizes(const DesignSettings& s, double height_mm) {
  const double lattice = shell_lattice_mm(s, height_mm);
  const double target = s.cell_mm > 0 ? s.cell_mm : std::clamp(height_mm / 16.0, 2.0, 10.0);
  const double steps = std::max(1.0, std::round(target / lattice));
  return {lattice, steps * lattice};
}

UpperPart summarize_upper(const mass::Moments& fixed_mass_u,
                          const std::vector<mass::Moments>& regions, const std::vector<double>& phi,
                          double rho, const PreparedUpper& upper) {
  mass::Moments m = fixed_mass_u;
  for (std::size_t i = 0; i < regions.size(); ++i) {
    m.zeroth += rho * phi[i] * regions[i].zeroth;
    m.first += rho * phi[i] * regions[i].first;
  }
  UpperPart u;
  u.mass_g = m.zeroth;
  u.centroid_above_interface_mm = m.first.z() / m.zeroth;
  u.footprint_radius_mm = upper.footprint_radius_mm;
  u.height_mm = upper.height_mm;
  return u;
}

}  // namespace

std::string shift_note(const Vec2& shift_mm) {
  if (!(shift_mm.norm() > 1e-9)) return {};
  return fmt::format("{} {:.2f} mm ({:+.2f}, {:+.2f}) mm on the base", kShiftNotePrefix,
                     shift_mm.norm(), shift_mm.x(), shift_mm.y());
}

void update_shift_note(Design& d) {
  std::erase_if(d.notes, [](const std::string& n) { return n.starts_with(kShiftNotePrefix); });
  if (std::string note = shift_note(d.shift_mm); !note.empty()) d.notes.push_back(note);
}

mesh::TriangleMesh cells_mesh(const mass::Grid& g, const std::vector<std::size_t>& cells) {
  std::vector<char> in(g.size(), 0);
  for (std::size_t c : cells) in[c] = 1;
  mesh::TriangleMesh m;
  std::map<std::array<int, 3>, std::uint32_t> corner;
  auto vertex = [&](int i, int j, int k) {
    auto [it, fresh] = corner.try_emplace({i, j, k}, static_cast<std::uint32_t>(m.vertices.size()));
    if (fresh) m.vertices.push_back(g.cell_min(i, j, k));
    return it->second;
  };
  auto occupied = [&](int i, int j, int k) {
    return i >= 0 && j >= 0 && k >= 0 && i < g.nx && j < g.ny && k < g.nz && in[g.index(i, j, k)];
  };
  // Each of a cell's six faces that borders a cell outside the set, wound outward.
  for (std::size_t c : cells) {
    const int i = static_cast<int>(c % g.nx), j = static_cast<int>((c / g.nx) % g.ny),
              k = static_cast<int>(c / (static_cast<std::size_t>(g.nx) * g.ny));
    auto quad = [&](std::array<int, 3> a, std::array<int, 3> b, std::array<int, 3> cc,
                    std::array<int, 3> d) {
      const std::uint32_t va = vertex(i + a[0], j + a[1], k + a[2]),
                          vb = vertex(i + b[0], j + b[1], k + b[2]),
                          vc = vertex(i + cc[0], j + cc[1], k + cc[2]),
                          vd = vertex(i + d[0], j + d[1], k + d[2]);
      m.triangles.push_back({va, vb, vc});
      m.triangles.push_back({va, vc, vd});
    };
    if (!occupied(i - 1, j, k)) quad({0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0});
    if (!occupied(i + 1, j, k)) quad({1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1});
    if (!occupied(i, j - 1, k)) quad({0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1});
    if (!occupied(i, j + 1, k)) quad({0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0});
    if (!occupied(i, j, k - 1)) quad({0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0});
    if (!occupied(i, j, k + 1)) quad({0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1});
  }
  return m;
}

namespace {

// A cell's infill anchors beyond the calibration cube's share (docs/layer_model.md): the
// slicer lays fraction × V + κ(1 − fraction)(E − r·V), with V the sparse volume, E its
// boundary length × layer height, κ the profile's anchor_mm and r the cube's boundary per
// area; so the fraction scales V − κ(E − r·V) and κ(E − r·V) is laid whatever it is. At most
// half of V (a sliver of sparse infill is mostly anchors).
mass::Moments infill_anchor(const mass::Moments& volume, const mass::Moments& edge,
                            const print_model::DensityProfile& profile) {
  if (!(profile.anchor_mm > 0)) return {};
  mass::Moments anchor = profile.anchor_mm * (edge - profile.cube_edge_per_mm2 * volume);
  if (anchor.zeroth > 0.5 * volume.zeroth) anchor = (0.5 * volume.zeroth / anchor.zeroth) * anchor;
  return anchor;
}

// The layer, lattice and grid counts over U's bounding box, refused before any memory is
// taken (the lattice only for the 3D-shell model).
Status check_work(const PreparedUpper& upper, const DesignSettings& s, const Sizes& sizes) {
  const Vec3 size = mesh::bounding_box(upper.mesh).size();
  auto count = [&](double step) {
    return (size.x() / step + 1) * (size.y() / step + 1) * (size.z() / step + 1);
  };
  const double layers = size.z() / s.print.layer_height_mm + 1, cells = count(sizes.cell_mm);
  const double points = shell_model(s) == "3d shell" ? count(sizes.lattice_mm) : 0.0;
  if (layers > s.max_layers || cells > s.max_grid_cells || points > s.max_lattice_points)
    return make_error(
        ErrorCode::kLimit,
        fmt::format("U is {:.0f} × {:.0f} × {:.0f} mm: it would print in {:.0f} layers of {:g} mm "
                    "and its region grid would have {:.2g} cells{} (limits {:.0f} layers, {:.2g} "
                    "cells{}); is the model in the units it was read in? Check --units, or give "
                    "--height",
                    size.x(), size.y(), size.z(), layers, s.print.layer_height_mm, cells,
                    points > 0 ? fmt::format(", its infill lattice {:.2g} points", points) : "",
                    s.max_layers, s.max_grid_cells,
                    points > 0 ? fmt::format(", {:.2g} points", s.max_lattice_points) : ""));
  return ok_status();
}

// What every pass of the design shares.
struct DesignProblem {
  DesignProblem(const PreparedUpper& u, const DesignSettings& s, const UpperModel& m)
      : upper(u), settings(s), regions(m) {}
  const PreparedUpper& upper;
  const DesignSettings& settings;
  double rho_u = 0.0, rho_l = 0.0;  // each part's own density, g/mm³ (U; L and the peg on it)
  const UpperModel& regions;
  mass::Moments movable_mass_u;  // fixed-density mass that moves with U: shell, peg in socket
  double phi_min = 0.0, phi_max = 1.0;
  double pocket_wall_mm = 0.0;
  double base_min_height_mm = 0.0;
};

// The outcome of alternating Phase 2 and Phase 1 until neither changes.
struct Alternation {
  BaseFit fit;
  Vec2 shift = Vec2::Zero();
  std::vector<double> phi;
  int rounds = 0;
};

// The weight as Phase 2 sees it: a fixed mass on the axis, in a pocket placed for the last
// round's base (or, in the first round, a nearly flat one). Raises limits.min_height_mm to
// the height the pocket needs at curvature `pocket_a`.
Result<AxisMass> weight_axis_mass(const DesignProblem& p, const std::optional<WeightPocket>& pocket,
                                  double pocket_a, BaseLimits& limits) {
  const WeightSpec& weight = *p.settings.weight;
  const double least = least_base_height_mm(pocket_a, weight, p.pocket_wall_mm);
  limits.min_height_mm = std::max(p.base_min_height_mm, least * (1.0 + 1e-9));
  WeightPocket provisional;
  if (pocket) {
    provisional = *pocket;
  } else {
    Result<WeightPocket> flat =
        place_pocket(weight, BaseShape{pocket_a, std::sqrt(least / pocket_a)}, p.pocket_wall_mm);
    if (!flat) return flat.error();
    provisional = *flat;
  }
  const mass::Moments net = pocket_mass_moments(provisional, p.rho_l);
  if (!(net.zeroth > 0) || !(net.first.z() >= 0))
    return make_error(ErrorCode::kInfeasible,
                      fmt::format("the weight {} ({:.2f} g) is not heavier than the plastic its "
                                  "cavity removes ({:.2f} g): it cannot lower the centre of mass; "
                                  "use a denser weight (steel, coins)",
                                  weight.name, weight.mass_g(), weight.mass_g() - net.zeroth));
  return AxisMass{net.zeroth, net.first.z()};
}

// Phase 1 for the base `shape`: the infill fractions (and U's shift) that put the centre of
// mass on the axis as low as possible.
Result<InfillSolution> solve_phase1(const DesignProblem& p, const BaseShape& shape,
                                    const std::optional<WeightPocket>& pocket) {
  Result<mesh::TriangleMesh> plain_base =
      base_mesh(shape, std::nullopt, {}, cavity_in_base(pocket));
  if (!plain_base) return plain_base.error();
  InfillProblem problem;
  const Vec3 lift(0, 0, shape.height_mm());
  for (const mass::Moments& r : p.regions.infill)
    problem.region_volumes.push_back(r.translated(lift));
  problem.movable_fixed_mass = p.movable_mass_u.translated(lift);
  problem.base_fixed_mass = p.rho_l * mass::solid_moments(*plain_base) + weight_moments(pocket);
  problem.density_g_mm3 = p.rho_u;
  problem.min_fraction = p.phi_min;
  problem.max_fraction = p.phi_max;
  return solve_infill(problem);
}

// Phase 2 (the base) and Phase 1 (the infill) in turn, until neither changes. A weight's
// pocket depends on the base's curvature (how low a wall allows it): each round places it in
// the last round's base, so Phase 2 sees it as a fixed mass on the axis, and the base must be
// tall enough for it. The alternation settles both together.
Result<Alternation> alternate_phases(const DesignProblem& p, BaseLimits& limits,
                                     const ProgressFn& progress) {
  const DesignSettings& s = p.settings;
  Alternation out;
  out.phi.assign(p.regions.infill.size(), p.phi_min);
  std::optional<WeightPocket> pocket;
  double pocket_a = 1e-4;  // curvature the pocket was last placed for: first, nearly flat
  for (out.rounds = 1; out.rounds <= s.max_rounds; ++out.rounds) {
    report_progress(progress, "optimising", static_cast<double>(out.rounds) / s.max_rounds);
    UpperPart summary =
        summarize_upper(p.movable_mass_u, p.regions.infill, out.phi, p.rho_u, p.upper);
    summary.density_g_cm3 = s.upper_density_g_cm3();
    AxisMass extra;
    if (s.weight) {
      Result<AxisMass> weight = weight_axis_mass(p, pocket, pocket_a, limits);
      if (!weight) return weight.error();
      extra = *weight;
    }
    Result<BaseFit> next = fit_base(summary, s.base_density_g_cm3(), s.weights, limits, extra);
    if (!next) {
      if (!s.weight || next.error().code != ErrorCode::kInfeasible) return next.error();
      Error e = next.error();
      e.message += fmt::format(
          " (the pocket for {} needs a base at least {:.1f} mm high: a smaller weight needs "
          "less)",
          s.weight->name, limits.min_height_mm);
      return e;
    }
    if (s.weight) {
      Result<WeightPocket> placed = place_pocket(*s.weight, next->shape, p.pocket_wall_mm);
      pocket_a = next->shape.a_per_mm;
      if (!placed) {
        // Phase 2 kept the last round's least height, and the curvature has changed since:
        // raise the least height for this curvature and go round again.
        if (out.rounds == s.max_rounds) return placed.error();
        out.fit = *next;
        continue;
      }
      pocket = *placed;
    }
    Result<InfillSolution> solution = solve_phase1(p, next->shape, pocket);
    if (!solution) return solution.error();

    double change = 0;
    for (std::size_t i = 0; i < out.phi.size(); ++i)
      change = std::max(change, std::abs(solution->fractions[i] - out.phi[i]));
    const bool base_same =
        out.rounds > 1 &&
        std::abs(next->shape.a_per_mm - out.fit.shape.a_per_mm) <= 1e-9 * out.fit.shape.a_per_mm &&
        std::abs(next->shape.radius_mm - out.fit.shape.radius_mm) <= 1e-7;
    out.phi = solution->fractions;
    out.shift = solution->shift_mm;
    out.fit = *next;
    if (base_same && change <= 1e-7) break;
  }
  out.rounds = std::min(out.rounds, s.max_rounds);
  return out;
}

// The nominal % of each region as the slicer will get it (to 0.1 %).
std::vector<double> region_nominals(const DesignProblem& p, const std::vector<double>& phi) {
  std::vector<double> nominal;
  for (double f : phi)
    nominal.push_back(std::round(p.settings.density.nominal_for_fraction(f) * 10.0) / 10.0);
  return nominal;
}

// Levels of a few mm³ (under kTinyLevelMm3 and under 1 % of U's sparse infill) join the
// level nearest in density: each level is a modifier mesh for the slicer, and one of a few
// cells is noise to it. Returns the new nominals; `merged` counts the levels that went.
constexpr double kTinyLevelMm3 = 50.0;
std::vector<double> merge_tiny_levels(const DesignProblem& p, std::vector<double> nominal,
                                      int& merged) {
  merged = 0;
  for (;;) {
    std::map<long, double> volume;  // by nominal × 10
    for (std::size_t i = 0; i < nominal.size(); ++i)
      volume[std::lround(nominal[i] * 10.0)] += p.regions.infill[i].zeroth;
    if (volume.size() < 2) return nominal;
    const double total = p.regions.infill_total.zeroth;
    auto tiny = volume.end();
    for (auto it = volume.begin(); it != volume.end(); ++it)
      if (it->second < kTinyLevelMm3 && it->second < 0.01 * total &&
          (tiny == volume.end() || it->second < tiny->second))
        tiny = it;
    if (tiny == volume.end()) return nominal;
    auto next = std::next(tiny);
    auto into = tiny == volume.begin() ? next
                : next == volume.end() ? std::prev(tiny)
                : next->first - tiny->first <= tiny->first - std::prev(tiny)->first
                    ? next
                    : std::prev(tiny);
    for (double& n : nominal)
      if (std::lround(n * 10.0) == tiny->first) n = into->first / 10.0;
    ++merged;
  }
}

// U's volume moments (U frame) with every region's sparse infill at its printed fraction.
mass::Moments printed_upper_volume(const DesignProblem& p, const std::vector<double>& nominal) {
  mass::Moments upper_volume = p.regions.solid;
  for (std::size_t i = 0; i < p.regions.infill.size(); ++i)
    upper_volume -=
        (1.0 - p.settings.density.fraction_for_nominal(nominal[i])) * p.regions.infill[i];
  return upper_volume;
}

// The density levels with their meshes; `d.grid` is already in the toy frame.
void place_levels(const DesignProblem& p, const std::vector<double>& nominal, Design& d) {
  std::map<long, InfillLevel> by_level;
  d.cell_fraction.assign(d.grid.size(), 0.0);
  for (std::size_t i = 0; i < p.regions.infill.size(); ++i) {
    const double printed = p.settings.density.fraction_for_nominal(nominal[i]);
    d.cell_fraction[p.regions.cells[i]] = printed;
    InfillLevel& level = by_level[std::lround(nominal[i] * 10.0)];
    level.nominal_percent = nominal[i];
    level.fraction = printed;
    level.cells.push_back(p.regions.cells[i]);
    level.infill_volume_mm3 += p.regions.infill[i].zeroth;
    level.anchor_mm3 += p.regions.anchor_mm3[i];
  }
  for (auto& [key, level] : by_level) {
    level.region = cells_mesh(d.grid, level.cells);
    d.levels.push_back(std::move(level));
  }
}

// The toy the alternation settled on, from its actual meshes: pocket, levels, U placed and
// L with its peg, and the check of the whole.
Status finish_design(const DesignProblem& p, const Alternation& a, Design& d) {
  const DesignSettings& s = p.settings;
  const PreparedUpper& upper = p.upper;
  d.rounds = a.rounds;
  d.base = a.fit.shape;
  d.base_fit = a.fit;
  d.shift_mm = a.shift;
  if (s.weight) {
    Result<WeightPocket> placed = place_pocket(*s.weight, d.base, p.pocket_wall_mm);
    if (!placed) return placed.error();
    d.pocket = *placed;
    d.notes.push_back(fmt::format(
        "weight pocket: {} ({:.2f} g) in a {:.2f} mm × {:.2f} mm cavity at z {:.2f}–{:.2f} mm; "
        "pause the print of L at plate z {:.2f} mm to put it in",
        s.weight->name, s.weight->mass_g(), 2 * d.pocket->cavity_radius_mm,
        d.pocket->cavity_height_mm, d.pocket->bottom_z_mm, d.pocket->top_z_mm(),
        d.pocket->closing_plate_z_mm(d.base)));
  }
  if (a.shift.norm() > 1e-9) d.notes.push_back(shift_note(a.shift));

  const Vec3 to_toy(a.shift.x(), a.shift.y(), d.base.height_mm());
  d.grid = p.regions.grid;
  d.grid.origin += to_toy;

  d.upper_toy = upper.mesh;
  for (Vec3& v : d.upper_toy.vertices) v += to_toy;
  std::optional<PegOnBase> peg;
  if (upper.peg.present)
    peg = PegOnBase{upper.peg.center_mm + a.shift, upper.peg.radius_mm, upper.peg.height_mm};
  Result<mesh::TriangleMesh> base = base_mesh(d.base, peg, {}, cavity_in_base(d.pocket));
  if (!base) return base.error();
  d.base_toy = std::move(*base);
  const mass::Moments base_volume = mass::solid_moments(d.base_toy);
  d.base_volume_mm3 = base_volume.zeroth;
  auto check_with = [&](const std::vector<double>& nominal) {
    return check_toy(p.rho_u * printed_upper_volume(p, nominal).translated(to_toy),
                     p.rho_l * base_volume + weight_moments(d.pocket), d.base,
                     upper.footprint_radius_mm);
  };
  std::vector<double> nominal = region_nominals(p, a.phi);
  d.check = check_with(nominal);
  // Tiny levels go only when the toy does not notice: the axis within 5 µm, the margin kept.
  int merged = 0;
  const std::vector<double> fewer = merge_tiny_levels(p, nominal, merged);
  if (merged > 0) {
    const ToyCheck c = check_with(fewer);
    if (c.off_axis_mm <= d.check.off_axis_mm + 0.005 &&
        c.margin_ratio <= std::max(s.margin, d.check.margin_ratio) + 1e-9 &&
        c.rights_itself() == d.check.rights_itself()) {
      nominal = fewer;
      d.check = c;
      d.notes.push_back(fmt::format(
          "{} density level(s) of under {:.0f} mm³ of infill merged into the nearest level (the "
          "centre of mass stays within 5 µm of where it was)",
          merged, kTinyLevelMm3));
    }
  }
  place_levels(p, nominal, d);
  if (upper.footprint_radius_mm > d.base.radius_mm + 1e-9)
    d.notes.push_back(
        fmt::format("U's footprint ({:.1f} mm radius) overhangs the base's rim ({:.1f} mm)",
                    upper.footprint_radius_mm, d.base.radius_mm));
  return ok_status();
}

}  // namespace

Result<UpperModel> model_upper(const PreparedUpper& upper, const DesignSettings& s,
                               const ProgressFn& progress) {
  const Sizes sizes = choose_sizes(s, upper.height_mm);
  if (Status bounded = check_work(upper, s, sizes); !bounded) return bounded.error();
  report_progress(progress, "mass properties", 0.0);
  UpperModel r;
  const mesh::BoundingBox box = mesh::bounding_box(upper.mesh);
  r.grid = mass::grid_covering(box.min, box.max, sizes.cell_mm, Vec3::Zero(), 0.0);
  r.lattice_mm = sizes.lattice_mm;
  PrintedUpper printed = print_upper(upper.mesh, s, r.grid, sizes.lattice_mm, progress);
  r.solid = printed.solid;
  const std::vector<mass::Moments>& cell_infill = printed.sparse;
  for (std::size_t c = 0; c < cell_infill.size(); ++c) {
    if (cell_infill[c].zeroth <= 0) continue;
    mass::Moments volume = cell_infill[c];
    const mass::Moments anchor = c < printed.sparse_edge.size()
                                     ? infill_anchor(volume, printed.sparse_edge[c], s.density)
                                     : mass::Moments{};
    volume -= anchor;
    r.cells.push_back(c);
    r.infill.push_back(volume);
    r.anchor_mm3.push_back(anchor.zeroth);
    r.infill_total += volume;
  }
  r.made_for = s;
  r.upper_triangles = upper.mesh.triangles.size();
  return r;
}

bool models_upper_for(const UpperModel& m, const DesignSettings& s, const PreparedUpper& upper) {
  const DesignSettings& f = m.made_for;
  const print_model::PrintProfile &a = f.print, &b = s.print;
  const Sizes sizes = choose_sizes(s, upper.height_mm);
  return shell_model(f) == shell_model(s) && f.density.slicer == s.density.slicer &&
         f.density.anchor_mm == s.density.anchor_mm &&
         f.density.cube_edge_per_mm2 == s.density.cube_edge_per_mm2 && a.nozzle_mm == b.nozzle_mm &&
         a.line_width_mm == b.line_width_mm && a.layer_height_mm == b.layer_height_mm &&
         a.first_layer_height() == b.first_layer_height() && a.perimeters == b.perimeters &&
         a.top_layers == b.top_layers && a.bottom_layers == b.bottom_layers &&
         f.cell_mm == s.cell_mm && f.lattice_mm == s.lattice_mm && f.max_layers == s.max_layers &&
         f.max_lattice_points == s.max_lattice_points && f.max_grid_cells == s.max_grid_cells &&
         sizes.lattice_mm == m.lattice_mm && sizes.cell_mm == m.grid.cell_mm &&
         upper.mesh.triangles.size() == m.upper_triangles;
}

Result<Design> design_toy(const PreparedUpper& upper, const DesignSettings& s,
                          const ProgressFn& progress) {
  Result<UpperModel> model = model_upper(upper, s, progress);
  if (!model) return model.error();
  return design_toy(upper, s, *model, progress);
}

Result<Design> design_toy(const PreparedUpper& upper, const DesignSettings& s,
                          const UpperModel& model, const ProgressFn& progress) {
  assert(models_upper_for(model, s, upper) && "U's model was made for other settings");
  DesignProblem p(upper, s, model);
  p.rho_u = s.upper_density_g_cm3() / 1000.0;
  p.rho_l = s.base_density_g_cm3() / 1000.0;
  // U's mesh joins the design once it is made: the passes below copy `start`.
  Design start;
  start.notes = upper.notes;
  start.lattice_mm = model.lattice_mm;
  start.shell_rules = shell_model(s);
  start.upper_density_g_cm3 = s.upper_density_g_cm3();
  start.base_density_g_cm3 = s.base_density_g_cm3();
  start.upper_volume_mm3 = p.regions.solid.zeroth;
  start.infill_volume_mm3 = p.regions.infill_total.zeroth;
  start.shell_volume_mm3 = p.regions.shell().zeroth;
  if (p.regions.infill.empty())
    start.notes.push_back(
        "U is too thin for sparse infill: it prints solid, and only the base balances it");

  mass::Moments peg_volume;
  if (upper.peg.present)
    peg_volume = mass::solid_moments(
        cylinder_mesh(upper.peg.center_mm, upper.peg.radius_mm, 0.0, upper.peg.height_mm, 64));
  // (the peg is printed with L, in L's material)
  p.movable_mass_u = p.rho_u * p.regions.shell() + p.rho_l * peg_volume;

  p.phi_min = s.density.fraction_for_nominal(s.min_infill_percent);
  p.phi_max = s.density.fraction_for_nominal(s.max_infill_percent);
  if (!(p.phi_min > 0 && p.phi_min <= p.phi_max))
    return make_error(
        ErrorCode::kInvalidArgument,
        fmt::format("--min-infill {:.1f} % maps to a volume fraction of {:.3f} in density profile "
                    "\"{}\"; choose a minimum the profile covers",
                    s.min_infill_percent, p.phi_min, s.density.name));

  BaseLimits limits;
  limits.max_radius_mm = 0.5 * std::min(s.printer.bed_x_mm, s.printer.bed_y_mm) - 5.0;
  limits.max_total_height_mm = s.printer.max_height_mm;
  limits.margin = s.margin;
  p.pocket_wall_mm = pocket_wall_mm(s.print.wall_thickness_mm(), s.print.top_thickness_mm(),
                                    s.print.bottom_thickness_mm());
  p.base_min_height_mm = limits.min_height_mm;

  // The closed forms of Phase 2 and the tessellated meshes the toy is verified on differ
  // by a few parts in 10⁵; the limit is tightened by that difference until the verified
  // toy meets the margin the user asked for.
  Design d;
  for (int pass = 0; pass < 4; ++pass) {
    Result<Alternation> settled = alternate_phases(p, limits, progress);
    if (!settled) return settled.error();
    d = start;
    if (Status done = finish_design(p, *settled, d); !done) return done.error();
    const double excess = d.check.margin_ratio - s.margin;
    if (excess <= 0 || d.check.margin_ratio >= 1.0) break;
    limits.margin -= excess + 1e-7;
  }
  report_progress(progress, "optimising", 1.0);
  d.upper = upper;
  return d;
}

}  // namespace rolypoly::design
