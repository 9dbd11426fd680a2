// verify_print: read the G-code once, find U and L in it, attribute every move to the part
// under the nozzle, check that it prints this design, and judge the toy (verify/verify.h).

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <tuple>

#include "gcode/toolpath.h"
#include "verify/attribution.h"
#include "verify/print_match.h"
#include "verify/verify.h"

namespace rolypoly::verify {
namespace {

constexpr double kCuraDefaultDiameterMm = 2.85;

bool is_cura(const gcode::FileInfo& info) {
  return info.slicer.find("Cura") != std::string::npos || !info.flavor.empty();
}

using Diameter = std::pair<double, std::string>;  // mm, where it came from

// The filament diameter and where it came from, or an error asking for it.
Result<Diameter> filament_diameter(const gcode::Toolpath& path, const VerifyOptions& options,
                                   const std::string& gcode_name) {
  const gcode::FileInfo& info = path.info;
  if (options.filament_diameter_mm) return Diameter{*options.filament_diameter_mm, "given"};
  if (info.filament_diameter_mm) return Diameter{*info.filament_diameter_mm, "the file's config"};
  if (info.cura_material_diameter_mm)
    return Diameter{*info.cura_material_diameter_mm, "Cura's settings block"};
  if (info.cura_material_volume_mm3 && info.footer_filament_mm && *info.footer_filament_mm > 0) {
    const double d = std::sqrt(4.0 * *info.cura_material_volume_mm3 /
                               (std::numbers::pi * *info.footer_filament_mm));
    if (d > 0.5 && d < 5) return Diameter{d, "Cura's material volume and filament length"};
  }
  bool linear = false;
  for (const gcode::ToolMove& m : path.moves)
    if (!(m.flags & gcode::ToolMove::kVolumetric)) linear = true;
  if (!linear || info.config_volumetric_e) return Diameter{0.0, "unneeded"};
  if (is_cura(info)) return Diameter{kCuraDefaultDiameterMm, "Cura's default (not in the file)"};
  return make_error(ErrorCode::kInvalidArgument,
                    "the file does not state its filament diameter: give it with "
                    "--filament-diameter MM (1.75 or 2.85)",
                    gcode_name);
}

mass::Moments mass_moments(const mass::Moments& volume, double density_g_cm3) {
  return (density_g_cm3 / 1000.0) * volume;
}

// L's first moment turned about the axis to point the way U's does: L is a solid of
// revolution, glued at any turn, so its offset counts in the worst direction.
mass::Moments worst_turn(const mass::Moments& base, const mass::Moments& upper) {
  const Vec2 u = upper.first.head<2>(), b = base.first.head<2>();
  if (b.norm() == 0) return base;
  const double angle = (u.norm() > 0 ? std::atan2(u.y(), u.x()) : 0.0) - std::atan2(b.y(), b.x());
  const Mat3 r = Eigen::AngleAxisd(angle, Vec3::UnitZ()).toRotationMatrix();
  mass::Moments out = base;
  out.first = r * base.first;
  out.second = r * base.second * r.transpose();
  return out;
}

std::string fit_text(const char* name, const PartFit& f) {
  std::string labels;
  for (const std::string& l : f.object_labels) {
    if (!labels.empty()) labels += ", ";
    labels += l;
  }
  return fmt::format(
      "{} at ({:.2f}, {:.2f}) mm turned {:.2f}°{} (outer walls {:.3f} mm rms from the mesh, "
      "{:.1f} % off it{})",
      name, f.toy_to_plate.translation_mm.x(), f.toy_to_plate.translation_mm.y(), f.yaw_deg,
      f.yaw_observed ? "" : " (a solid of revolution: any turn)", f.rms_mm, 100.0 * f.far_fraction,
      labels.empty() ? "" : ", labelled " + labels);
}

// upper_grid_cell(design, identity, p) for toy-frame points of U, once a 0.5 mm piece: the three
// divisions by the cell size are multiplications by its reciprocal, except where the quotient
// lies within 1e-9 of a cell boundary (the two differ by a few units in the last place, 1e-13
// for a grid of 1,000 cells): there the division decides, so the cell is always the same.
class UpperCells {
 public:
  explicit UpperCells(const mass::Grid& grid) : grid_(grid), inverse_(1.0 / grid.cell_mm) {}
  int operator()(const Vec3& toy) const {
    const double i = index(toy.x(), grid_.origin.x()), j = index(toy.y(), grid_.origin.y()),
                 k = index(toy.z(), grid_.origin.z());
    if (!(i >= 0 && j >= 0 && k >= 0 && i < grid_.nx && j < grid_.ny && k < grid_.nz)) return -1;
    return static_cast<int>(i + grid_.nx * (j + grid_.ny * k));
  }

 private:
  double index(double p, double origin) const {
    const double d = p - origin;
    const double q = d * inverse_, f = std::floor(q);
    if (q - f < 1e-9 || q - f > 1.0 - 1e-9) return std::floor(d / grid_.cell_mm);
    return f;
  }
  const mass::Grid& grid_;
  double inverse_;
};

}  // namespace

Result<VerifyReport> verify_print(const std::filesystem::path& gcode_path, const Design& design,
                                  const gcode::ReadOptions& read, const ProgressFn& progress) {
  VerifyOptions options;
  options.filament_diameter_mm = read.filament_diameter_mm;
  return verify_print(gcode_path, design, options, progress);
}

Result<VerifyReport> verify_print(const std::filesystem::path& gcode_path, const Design& design,
                                  const VerifyOptions& options, const ProgressFn& progress) {
  const std::string name = gcode_path.string();
  if (!design.upper_mesh || !design.base_mesh)
    return make_error(ErrorCode::kInvalidArgument,
                      "the design record has no part meshes (load it with load_design_record)");
  if (options.filament_diameter_mm &&
      !(*options.filament_diameter_mm > 0.0 && *options.filament_diameter_mm < 100.0))
    return make_error(ErrorCode::kInvalidArgument,
                      "the filament diameter must be a positive number of millimetres");
  auto read = gcode::read_toolpath(gcode_path, {}, progress);
  if (!read) return read.error();
  const gcode::Toolpath& path = *read;
  const gcode::LayerTable layers(path);

  VerifyReport report;
  // A report block of another design: this G-code was made (and maybe corrected) for it.
  if (!path.info.rolypoly_design_hash.empty() && !design.hash.empty() &&
      path.info.rolypoly_design_hash != design.hash)
    return make_error(ErrorCode::kInvalidArgument,
                      fmt::format("this G-code was post-processed for another design (its report "
                                  "names design {}, this design is {}): slice this design's "
                                  "toy.3mf again",
                                  path.info.rolypoly_design_hash, design.hash),
                      name);

  auto diameter = filament_diameter(path, options, name);
  if (!diameter) return diameter.error();
  const double d = diameter->first;
  const double area = std::numbers::pi * d * d / 4.0;

  // Registration.
  std::pair<PartFit, PartFit> fits;
  if (options.registration) {
    fits = *options.registration;
    report.registration =
        "as measured before: " + fit_text("U", fits.first) + "; " + fit_text("L", fits.second);
  } else {
    std::vector<PartToFind> parts(2);
    parts[0] = {"U", "upper.stl", design.upper_mesh.get(), false, false, false, std::nullopt};
    parts[1] = {"L",         "base.stl", design.base_mesh.get(),
                true,        true,       design.base_axisymmetric(),
                std::nullopt};
    if (design.record.plate) {
      parts[0].first_guess = design.record.plate->upper.toy_to_plate;
      parts[1].first_guess = design.record.plate->base.toy_to_plate;
    }
    auto found = register_parts(path, layers, parts);
    if (!found) {
      Error e = found.error();
      if (e.where.empty()) e.where = name;
      return e;
    }
    fits = {(*found)[0], (*found)[1]};
    if (!fits.second.flipped)
      report.notes.push_back(
          "L was printed dome down, as base.stl lies, not flipped onto its flat top as toy.3mf "
          "places it");
    report.registration = "the outer walls fitted to the meshes: " + fit_text("U", fits.first) +
                          "; " + fit_text("L", fits.second);
    for (const auto& [f, what] : {std::pair{&fits.first, "U"}, std::pair{&fits.second, "L"}})
      if (design.record.plate &&
          (f->moved_from_guess_mm > 0.05 || std::abs(f->turned_from_guess_deg) > 0.05) &&
          f->yaw_observed)
        report.notes.push_back(fmt::format(
            "{} lies {:.2f} mm and {:.2f}° from design.json's placement (the slicer arranged "
            "the plate): measured where it was printed",
            what, f->moved_from_guess_mm, f->turned_from_guess_deg));
  }
  report.upper_to_plate = fits.first.toy_to_plate;
  report.base_to_plate = fits.second.toy_to_plate;
  report.upper.fit = fits.first;
  report.base.fit = fits.second;

  // Attribution. U's regions: 0..n−1 its design levels, n: outside every design cell.
  const record::DesignRecord& rec = design.record;
  const int n = static_cast<int>(rec.regions.size());
  const long cells = static_cast<long>(rec.grid.size());
  std::vector<int> level_of_cell(static_cast<std::size_t>(cells), -1);
  for (int l = 0; l < n; ++l)
    for (int c : rec.regions[static_cast<std::size_t>(l)].cells)
      level_of_cell[static_cast<std::size_t>(c)] = l;
  const UpperCells upper_cell(rec.grid);
  std::vector<PlacedPart> placed(2);
  placed[0].mesh = design.upper_mesh.get();
  placed[0].toy_to_plate = fits.first.toy_to_plate;
  placed[0].regions = n + 1;
  placed[0].region_of = [&](const Vec3& toy) {
    const int c = upper_cell(toy);
    const int l = c < 0 ? -1 : level_of_cell[static_cast<std::size_t>(c)];
    return l < 0 ? n : l;
  };
  placed[1].mesh = design.base_mesh.get();
  placed[1].toy_to_plate = fits.second.toy_to_plate;
  AttributionOptions ao;
  ao.filament_area_mm2 = area;
  ao.linear_is_volumetric = path.info.config_volumetric_e;
  const Attribution att = attribute_toolpath(path, layers, placed, ao);

  // The file's facts and the excluded material.
  gcode::ExtrusionReport& x = report.extrusion;
  x.filament_diameter_mm = d;
  x.filament_diameter_source = diameter->second;
  x.slicer = path.info.slicer;
  x.flavor = path.info.flavor;
  x.lines = path.lines;
  x.moves = path.gcode_moves;
  x.layers = layers.size();
  x.truncated_comment_lines = path.truncated_comment_lines;
  x.footer_filament_mm = path.info.footer_filament_mm;
  x.footer_filament_cm3 = path.info.footer_filament_cm3;
  x.estimated_time_s = path.info.time_normal_s ? path.info.time_normal_s : path.info.time_elapsed_s;
  x.by_class = att.excluded;
  for (const gcode::FeatureTotals& t : att.excluded) x.excluded_total += t;
  report.excluded_by_feature_mm3 = att.excluded_by_feature_mm3;
  report.excluded_retracted_mm = att.excluded_retracted_mm;
  if (diameter->second.rfind("Cura's default", 0) == 0)
    report.notes.push_back(fmt::format(
        "the G-code does not state its filament diameter: Cura's {:.2f} mm assumed (give "
        "--filament-diameter to change it)",
        d));

  // Parts. Every label class counts: a deposit on the part is the part's, whatever its label.
  const PartMaterial& um = att.parts[0];
  const PartMaterial& bm = att.parts[1];
  // Each part weighs at its own filament's density (design.json settings.materials).
  for (auto [pm, part, density] :
       {std::tuple{&um, &report.upper, rec.settings.material.density_g_cm3},
        std::tuple{&bm, &report.base, rec.settings.base_material.density_g_cm3}}) {
    part->by_class = pm->by_class;
    for (const gcode::FeatureTotals& t : pm->by_class) part->model += t;
    part->mass = mass::mass_properties(part->model.volume, density);
    part->retracted_mm = pm->retracted_mm;
    part->unretracted_mm = pm->unretracted_mm;
    part->volume_by_object_label_mm3 = pm->volume_by_object_label_mm3;
    x.model_total.volume.zeroth += part->model.volume.zeroth;
  }
  if (report.upper.model.volume.zeroth <= 0 || report.base.model.volume.zeroth <= 0)
    return make_error(ErrorCode::kInvalidArgument,
                      "no material lies on U or L where they were found in the G-code", name);

  // Regions: sparse infill per design level.
  constexpr auto kSparse = static_cast<std::size_t>(gcode::FeatureClass::kSparseInfill);
  constexpr auto kSolid = static_cast<std::size_t>(gcode::FeatureClass::kSolidInfill);
  for (int l = 0; l < n; ++l) {
    const record::RegionRecord& dr = rec.regions[static_cast<std::size_t>(l)];
    const gcode::ClassTotals& t = um.by_region[static_cast<std::size_t>(l)];
    double deposited = t[kSparse].volume.zeroth;
    if (dr.nominal_percent >= 99.95) deposited += t[kSolid].volume.zeroth;  // printed solid
    report.regions.push_back(
        {dr.nominal_percent, dr.fraction * dr.infill_volume_mm3 + dr.anchor_mm3, deposited});
  }
  report.upper_sparse_outside_regions_mm3 =
      um.by_region[static_cast<std::size_t>(n)][kSparse].volume.zeroth +
      um.outside_regions[kSparse].volume.zeroth;
  report.layer_height_mm = main_layer_height_mm(um);

  // Does the G-code print this design? Each check names its cause.
  PrintFacts facts;
  facts.layer_height_mm = report.layer_height_mm;
  facts.filament_source = diameter->second;
  facts.filament_diameter_mm = d;
  facts.filament_defaulted = diameter->second.rfind("Cura's default", 0) == 0;
  facts.upper = &um;
  facts.regions = &report.regions;
  if (Status s = check_print_matches(rec, facts); !s.ok()) {
    Error e = s.error();
    e.where = name;
    return e;
  }

  // The toy.
  const mass::Moments upper_g =
      mass_moments(report.upper.model.volume, rec.settings.material.density_g_cm3);
  mass::Moments base_g =
      mass_moments(report.base.model.volume, rec.settings.base_material.density_g_cm3);
  if (!fits.second.yaw_observed) base_g = worst_turn(base_g, upper_g);
  const mass::Moments weight = design::weight_moments(rec.weight_pocket);
  if (rec.weight_pocket)
    report.notes.push_back(fmt::format(
        "the weight in L's pocket ({}, {:.2f} g at toy z {:.2f} mm) is not in the G-code: it is "
        "added to the printed base's moments for the balance",
        rec.weight_pocket->weight.name, rec.weight_pocket->weight.mass_g(),
        rec.weight_pocket->weight_center_z_mm()));
  if (!fits.second.yaw_observed && base_g.zeroth > 0)
    report.notes.push_back(fmt::format(
        "L is a solid of revolution, glued at any turn: its centre of mass's {:.3f} mm off its "
        "axis counts in the worst direction",
        base_g.first.head<2>().norm() / base_g.zeroth));
  report.check =
      design::check_toy(upper_g, base_g + weight, rec.base.shape, rec.upper.footprint_radius_mm);
  report.verdict = judge(report.check, options.max_lean_deg);
  return report;
}

}  // namespace rolypoly::verify
