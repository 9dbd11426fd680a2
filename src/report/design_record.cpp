#include "report/design_record.h"

#include <fmt/core.h>

#include "mesh/write_stl.h"
#include "report/atomic_file.h"
#include "threemf/threemf_writer.h"

namespace rolypoly::report {
namespace {

using nlohmann::json;

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
json vec(const Vec2& v) { return json::array({v.x(), v.y()}); }
json mat(const Mat3& m) {
  json rows = json::array();
  for (int i = 0; i < 3; ++i) rows.push_back(json::array({m(i, 0), m(i, 1), m(i, 2)}));
  return rows;
}
json mass_json(const mass::MassProperties& p) {
  return {{"mass_g", p.mass_g}, {"center_of_mass_mm", vec(p.center_of_mass_mm)},
          {"inertia_g_mm2", mat(p.inertia_g_mm2)}};
}

}  // namespace

std::string DesignFiles::region_stl(const design::InfillLevel& level) const {
  return fmt::format("{}/infill_{:05.1f}pct.stl", region_folder, level.nominal_percent);
}

json design_json(const design::Design& d, const DesignInputs& in, const mesh::ValidationReport& v,
                 const DesignFiles& files) {
  const design::DesignSettings& s = in.settings;
  json defects = json::array();
  for (const mesh::Defect& defect : v.defects)
    defects.push_back({{"kind", mesh::to_string(defect.kind)}, {"count", defect.count},
                       {"where", defect.where}, {"repaired", defect.repaired}});
  json regions = json::array();
  for (const design::InfillLevel& level : d.levels)
    regions.push_back({{"nominal_infill_percent", level.nominal_percent},
                       {"volume_fraction", level.fraction},
                       {"infill_volume_mm3", level.infill_volume_mm3},
                       {"cells", level.cells},
                       {"file", files.region_stl(level)}});
  const design::ToyCheck& c = d.check;
  json doc = {
      {"tool", {{"name", "rolypoly"}, {"version", ROLYPOLY_VERSION}}},
      {"frame", "toy: z up, floor z = 0, the base's vertex at the origin, units mm"},
      {"input",
       {{"file", in.mesh_file.string()},
        {"units", in.units},
        {"up", design::to_string(in.up)},
        {"height_mm", in.height_mm ? json(*in.height_mm) : json(nullptr)},
        {"scale", in.scale ? json(*in.scale) : json(nullptr)},
        {"scale_to_mm", in.scale_applied},
        {"validation",
         {{"input_triangles", v.input_triangles}, {"triangles", v.output_triangles},
          {"shells", v.shells}, {"defects", defects}, {"repairs", v.repairs}}}}},
      {"settings",
       {{"material", {{"id", s.material.id}, {"name", s.material.name}, {"density_g_cm3", s.material.density_g_cm3}}},
        {"print",
         {{"id", s.print.id}, {"name", s.print.name}, {"nozzle_mm", s.print.nozzle_mm},
          {"line_width_mm", s.print.line_width_mm}, {"layer_height_mm", s.print.layer_height_mm},
          {"perimeters", s.print.perimeters}, {"top_layers", s.print.top_layers},
          {"bottom_layers", s.print.bottom_layers}, {"infill_pattern", s.print.infill_pattern},
          {"wall_thickness_mm", s.print.wall_thickness_mm()}, {"top_thickness_mm", s.print.top_thickness_mm()},
          {"bottom_thickness_mm", s.print.bottom_thickness_mm()}}},
        {"printer",
         {{"id", s.printer.id}, {"name", s.printer.name}, {"bed_x_mm", s.printer.bed_x_mm},
          {"bed_y_mm", s.printer.bed_y_mm}, {"max_height_mm", s.printer.max_height_mm}}},
        {"density_profile",
         {{"id", s.density.id}, {"name", s.density.name}, {"measured", s.density.measured},
          {"slicer", s.density.slicer}, {"pattern", s.density.pattern}}},
        {"weights", {{"lambda_s", s.weights.shape}, {"lambda_p", s.weights.stability}, {"lambda_d", s.weights.amplitude}}},
        {"min_infill_percent", s.min_infill_percent},
        {"max_infill_percent", s.max_infill_percent},
        {"margin_limit", s.margin},
        {"cell_mm", d.grid.cell_mm},
        {"lattice_mm", d.lattice_mm},
        {"cut_height_mm", d.upper.cut_height_mm},
        {"peg_enabled", in.upper.peg.enabled}}},
      {"upper",
       {{"file", files.upper_stl},
        {"height_mm", d.upper.height_mm},
        {"footprint_radius_mm", d.upper.footprint_radius_mm},
        {"footprint_area_mm2", d.upper.footprint_area_mm2},
        {"input_to_upper_offset_mm", vec(d.upper.offset_mm)},
        {"shift_on_base_mm", vec(d.shift_mm)},
        {"volume_mm3", d.upper_volume_mm3},
        {"shell_volume_mm3", d.shell_volume_mm3},
        {"infill_volume_mm3", d.infill_volume_mm3},
        {"mass", mass_json(c.upper)}}},
      {"base",
       {{"file", files.base_stl},
        {"a_per_mm", d.base.a_per_mm},
        {"radius_mm", d.base.radius_mm},
        {"height_mm", d.base.height_mm()},
        {"volume_mm3", d.base_volume_mm3},
        {"infill_percent", 100},
        {"mass", mass_json(c.base)},
        {"peg",
         d.upper.peg.present
             ? json{{"center_mm", vec(Vec2(d.upper.peg.center_mm + d.shift_mm))},
                    {"radius_mm", d.upper.peg.radius_mm},
                    {"height_mm", d.upper.peg.height_mm},
                    {"socket_radius_mm", d.upper.peg.socket_radius_mm()},
                    {"socket_depth_mm", d.upper.peg.socket_depth_mm()}}
             : json(nullptr)}}},
      {"grid",
       {{"origin_mm", vec(d.grid.origin)}, {"cell_mm", d.grid.cell_mm}, {"nx", d.grid.nx},
        {"ny", d.grid.ny}, {"nz", d.grid.nz}, {"index", "i + nx * (j + ny * k)"}}},
      {"regions", regions},
      {"result",
       {{"verdict", design::to_string(c.balance)},
        {"rights_itself", c.rights_itself()},
        {"mass", mass_json(c.whole)},
        {"righting_height_mm", c.righting_height_mm},
        {"margin_mm", c.margin_mm},
        {"margin_ratio", c.margin_ratio},
        {"off_axis_mm", c.off_axis_mm},
        {"lean_deg", c.lean_deg},
        {"lean_per_0_1mm_deg", c.lean_per_0_1mm_deg},
        {"stability_P", c.stability_term},
        {"shape_S", c.shape_term},
        {"amplitude_D_rad", c.amplitude_term},
        {"swing_amplitude_deg", c.amplitude_deg},
        {"objective", d.base_fit.objective},
        {"certified_gap", d.base_fit.certified_gap},
        {"rounds", d.rounds},
        {"distinct_levels", d.levels.size()}}},
      {"notes", d.notes},
  };
  return doc;
}

std::vector<std::pair<std::string, mesh::TriangleMesh>> print_plate(const design::Design& d,
                                                                    const print_model::PrinterProfile& printer) {
  const double h = d.base.height_mm();
  mesh::TriangleMesh upper = d.upper_toy;
  for (Vec3& p : upper.vertices) p.z() -= h;  // cut face on the bed
  mesh::TriangleMesh base = d.base_toy;
  // Flat top on the bed, dome up: a half turn about x keeps the orientation.
  for (Vec3& p : base.vertices) p = Vec3(p.x(), -p.y(), h - p.z());
  const mesh::BoundingBox bu = mesh::bounding_box(upper), bb = mesh::bounding_box(base);
  const double gap = 10.0;
  const double total = bu.size().x() + gap + bb.size().x();
  const double x0 = 0.5 * (printer.bed_x_mm - total), yc = 0.5 * printer.bed_y_mm;
  const Vec3 du(x0 - bu.min.x(), yc - 0.5 * (bu.min.y() + bu.max.y()), -bu.min.z());
  const Vec3 db(x0 + bu.size().x() + gap - bb.min.x(), yc - 0.5 * (bb.min.y() + bb.max.y()), -bb.min.z());
  for (Vec3& p : upper.vertices) p += du;
  for (Vec3& p : base.vertices) p += db;
  return {{"upper", std::move(upper)}, {"base", std::move(base)}};
}

Status write_design_folder(const design::Design& d, const DesignInputs& in,
                           const mesh::ValidationReport& v, const std::filesystem::path& folder) {
  const DesignFiles files;
  std::error_code ec;
  std::filesystem::create_directories(folder / files.region_folder, ec);
  if (ec) return make_error(ErrorCode::kIo, "cannot create the output folder: " + ec.message(), folder.string());
  if (Status s = mesh::write_stl(d.upper_toy, folder / files.upper_stl, "rolypoly upper part U, toy frame, mm"); !s)
    return s;
  if (Status s = mesh::write_stl(d.base_toy, folder / files.base_stl, "rolypoly base L, toy frame, mm"); !s)
    return s;
  for (const design::InfillLevel& level : d.levels) {
    const std::string header = fmt::format("rolypoly infill region {:.1f} %, toy frame, mm", level.nominal_percent);
    if (Status s = mesh::write_stl(level.region, folder / files.region_stl(level), header); !s) return s;
  }
  std::vector<threemf::BuildObject> plate;
  for (auto& [name, m] : print_plate(d, in.settings.printer)) plate.push_back({name, std::move(m)});
  if (Status s = threemf::write_3mf(plate, folder / files.plate_3mf); !s) return s;
  return write_file_atomically(folder / files.design_json, design_json(d, in, v, files).dump(2) + "\n");
}

}  // namespace rolypoly::report
