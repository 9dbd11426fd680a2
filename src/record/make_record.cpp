#include "record/make_record.h"

#include <fmt/format.h>

#include "design/gluing_jig.h"
#include "mesh/triangle_mesh.h"

namespace rolypoly::record {

std::string DesignFiles::region_stl(const design::InfillLevel& level) const {
  return fmt::format("{}/infill_{:05.1f}pct.stl", region_folder, level.nominal_percent);
}

std::vector<std::string> DesignFiles::all(const design::Design& d) const {
  std::vector<std::string> names;
  if (printable) {
    names = {upper_stl, base_stl, plate_3mf, cura_3mf, region_folder + "/regions.json"};
    for (const design::InfillLevel& level : d.levels) names.push_back(region_stl(level));
  }
  names.push_back(design_json);
  names.insert(names.end(), extra.begin(), extra.end());
  return names;
}

namespace {

// The peg when L has one, else the printed jig when it was written (design/gluing_jig.h),
// else nothing (the jig could not be made).
AlignmentRecord alignment(const design::Design& d, const DesignFiles& files) {
  if (d.upper.peg.present) return {"peg", d.upper.peg.clearance_mm, ""};
  for (const std::string& f : files.extra)
    // The jig's two clearances add up: at L's rim and around U's foot.
    if (f == "jig.stl") return {"jig", 2 * design::JigOptions{}.clearance_mm, f};
  return {};
}

}  // namespace

DesignRecord make_design_record(const design::Design& d, const DesignInputs& in,
                                const mesh::ValidationReport& v, const DesignFiles& files) {
  const design::DesignSettings& s = in.settings;
  DesignRecord r;
  r.tool_version = ROLYPOLY_VERSION;

  r.input.file = in.mesh_file.string();
  r.input.units = in.units;
  r.input.up = design::to_string(in.up);
  r.input.height_mm = in.height_mm;
  r.input.scale = in.scale;
  r.input.scale_to_mm = in.scale_applied;
  r.input.input_triangles = v.input_triangles;
  r.input.triangles = v.output_triangles;
  r.input.shells = v.shells;
  for (const mesh::Defect& defect : v.defects)
    r.input.defects.push_back(
        {mesh::to_string(defect.kind), defect.count, defect.where, defect.repaired});
  r.input.repairs = v.repairs;

  r.settings.material = s.upper_material();
  r.settings.base_material = s.lower_material();
  r.settings.base_material_choice = in.base_material_choice;
  r.settings.print = s.print;
  r.settings.printer = s.printer;
  r.settings.density_profile = s.density;
  r.settings.weights = s.weights;
  r.settings.min_infill_percent = s.min_infill_percent;
  r.settings.max_infill_percent = s.max_infill_percent;
  r.settings.margin_limit = s.margin;
  r.settings.cell_mm = d.grid.cell_mm;
  r.settings.lattice_mm = d.lattice_mm;
  r.settings.shell_rules = d.shell_rules;
  r.settings.cut_height_mm = d.upper.cut_height_mm;
  r.settings.peg_enabled = in.upper.peg.enabled;

  r.upper.file = files.upper_stl;
  r.upper.height_mm = d.upper.height_mm;
  r.upper.footprint_radius_mm = d.upper.footprint_radius_mm;
  r.upper.footprint_area_mm2 = d.upper.footprint_area_mm2;
  r.upper.input_to_upper_offset_mm = d.upper.offset_mm;
  r.upper.shift_on_base_mm = d.shift_mm;
  if (!d.upper_toy.vertices.empty()) {
    const mesh::BoundingBox box = mesh::bounding_box(d.upper_toy);
    r.upper.bounds_min_mm = box.min;
    r.upper.bounds_max_mm = box.max;
  }
  r.upper.volume_mm3 = d.upper_volume_mm3;
  r.upper.shell_volume_mm3 = d.shell_volume_mm3;
  r.upper.infill_volume_mm3 = d.infill_volume_mm3;

  r.base.file = files.base_stl;
  r.base.shape = d.base;
  r.base.volume_mm3 = d.base_volume_mm3;
  r.base.infill_percent = 100.0;
  if (d.upper.peg.present)
    r.base.peg =
        PegRecord{d.upper.peg.center_mm + d.shift_mm, d.upper.peg.radius_mm, d.upper.peg.height_mm,
                  d.upper.peg.socket_radius_mm(), d.upper.peg.socket_depth_mm()};

  r.weight_pocket = d.pocket;
  r.grid = d.grid;
  for (const design::InfillLevel& level : d.levels) {
    RegionRecord region{level.nominal_percent,
                        level.fraction,
                        level.infill_volume_mm3,
                        {},
                        files.region_stl(level)};
    region.cells.assign(level.cells.begin(), level.cells.end());
    region.anchor_mm3 = level.anchor_mm3;
    r.regions.push_back(std::move(region));
  }
  r.result.check = d.check;
  r.result.objective = d.base_fit.objective;
  r.result.certified_gap = d.base_fit.certified_gap;
  r.result.objective_mass_term = d.base_fit.mass_ratio;
  r.result.base_to_upper_mass_ratio = d.base_fit.real_mass_ratio;
  r.result.rounds = d.rounds;
  if (in.verdict)
    r.result.verdict = VerdictRecord{in.verdict->ok(), in.verdict->headline,
                                     in.verdict->success_share, in.verdict->min_success};
  r.result.printable_files = files.printable;
  r.notes = d.notes;
  r.alignment = alignment(d, files);
  r.files = files.all(d);
  return r;
}

}  // namespace rolypoly::record
