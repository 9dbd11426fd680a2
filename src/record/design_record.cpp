#include "record/design_record.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/file_bytes.h"
#include "core/fnv1a.h"
#include "json_node.h"

namespace rolypoly::record {
namespace {

using nlohmann::json;

constexpr double kHuge = 1e9;  // mm, g, mm³: any sane value of a printable toy is below

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
json vec(const Vec2& v) { return json::array({v.x(), v.y()}); }
json mat(const Mat3& m) {
  json rows = json::array();
  for (int i = 0; i < 3; ++i) rows.push_back(json::array({m(i, 0), m(i, 1), m(i, 2)}));
  return rows;
}
json optional_number(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }
json text_or_null(const std::string& s) { return s.empty() ? json(nullptr) : json(s); }

json mass_json(const mass::MassProperties& p) {
  return {{"volume_mm3", p.volume_mm3},
          {"mass_g", p.mass_g},
          {"center_of_mass_mm", vec(p.center_of_mass_mm)},
          {"inertia_g_mm2", mat(p.inertia_g_mm2)}};
}

json transform_json(const RigidTransform& t) {
  return {{"rotation", mat(t.rotation)}, {"translation_mm", vec(t.translation_mm)}};
}

json input_json(const InputRecord& in) {
  json defects = json::array();
  for (const DefectRecord& d : in.defects)
    defects.push_back(
        {{"kind", d.kind}, {"count", d.count}, {"where", d.where}, {"repaired", d.repaired}});
  return {{"file", in.file},
          {"units", in.units},
          {"up", in.up},
          {"height_mm", optional_number(in.height_mm)},
          {"scale", optional_number(in.scale)},
          {"scale_to_mm", in.scale_to_mm},
          {"validation",
           {{"input_triangles", in.input_triangles},
            {"triangles", in.triangles},
            {"shells", in.shells},
            {"defects", defects},
            {"repairs", in.repairs}}}};
}

json material_json(const print_model::Material& m) {
  return {{"id", m.id},
          {"name", m.name},
          {"density_g_cm3", m.density_g_cm3},
          {"extrusion_multiplier", m.extrusion_multiplier},
          {"printed_density_g_cm3", m.printed_density_g_cm3()},
          {"filament_type", m.filament_type},
          {"nozzle_temperature_c", m.nozzle_temperature_c},
          {"first_layer_nozzle_temperature_c", m.first_layer_nozzle_temperature_c},
          {"bed_temperature_c", m.bed_temperature_c},
          {"first_layer_bed_temperature_c", m.first_layer_bed_temperature_c},
          {"max_volumetric_speed_mm3_s", m.max_volumetric_speed_mm3_s},
          {"abrasive", m.abrasive},
          {"min_nozzle_mm", m.min_nozzle_mm},
          {"density_holds_at_nozzle_c", m.density_holds_at_nozzle_c},
          {"base_candidate", m.base_candidate},
          {"density_source", m.density_source},
          {"print_note", m.print_note}};
}

json trial_json(const design::MaterialTrial& t) {
  json j = {{"material", t.material.id}, {"designed", t.designed}};
  if (t.designed) {
    j["objective"] = t.fit.objective;
    j["mass_term"] = t.fit.mass_ratio;
    j["real_mass_ratio"] = t.fit.real_mass_ratio;
    j["margin_limit"] = t.margin_limit;
    j["rights_itself"] = t.check.rights_itself();
    j["amplitude_deg"] = t.check.amplitude_deg;
    j["margin_mm"] = t.check.margin_mm;
    j["margin_ratio"] = t.check.margin_ratio;
    j["lean_per_0_1mm_deg"] = t.check.lean_per_0_1mm_deg;
    j["lean_per_0_1mm_glue_deg"] = t.check.lean_per_0_1mm_glue_deg;
    j["base_mass_g"] = t.check.base.mass_g;
    j["upper_mass_g"] = t.check.upper.mass_g;
  } else {
    j["failure"] = t.failure;
  }
  return j;
}

// --base-material auto: each candidate's eq. 23 and figures, the choice and its gain.
json choice_json(const std::optional<design::BaseMaterialChoice>& c) {
  if (!c) return nullptr;
  json trials = json::array();
  for (const design::MaterialTrial& t : c->trials) trials.push_back(trial_json(t));
  json out = {
      {"rule", "lowest eq. 23 objective among the designs that right themselves"},
      {"chosen", c->trials[c->chosen].material.id},
      {"trials", trials},
      {"reference", c->reference ? json(c->trials[*c->reference].material.id) : json(nullptr)}};
  out["gain_against_reference"] = nullptr;
  if (c->gain)
    out["gain_against_reference"] = {{"objective", c->gain->objective},
                                     {"amplitude_deg", c->gain->amplitude_deg},
                                     {"margin_mm", c->gain->margin_mm},
                                     {"lean_per_0_1mm_deg", c->gain->lean_per_0_1mm_deg},
                                     {"lean_per_0_1mm_glue_deg", c->gain->lean_per_0_1mm_glue_deg},
                                     {"base_mass_g", c->gain->base_mass_g}};
  return out;
}

json settings_json(const SettingsRecord& s) {
  const print_model::PrintProfile& p = s.print;
  json points = json::array();
  for (const auto& [nominal, fraction] : s.density_profile.points)
    points.push_back(json::array({nominal, fraction}));
  return {{"material", material_json(s.material)},
          {"materials",
           {{"upper", material_json(s.material)},
            {"base", material_json(s.base_material)},
            {"note",
             "density_g_cm3 is the filament's (what the G-code's E weighs); the mass model uses "
             "printed_density_g_cm3 = density × extrusion_multiplier"}}},
          {"base_material_choice", choice_json(s.base_material_choice)},
          {"print",
           {{"id", p.id},
            {"name", p.name},
            {"nozzle_mm", p.nozzle_mm},
            {"line_width_mm", p.line_width_mm},
            {"layer_height_mm", p.layer_height_mm},
            {"first_layer_height_mm", p.first_layer_height()},
            {"perimeters", p.perimeters},
            {"top_layers", p.top_layers},
            {"bottom_layers", p.bottom_layers},
            {"infill_pattern", p.infill_pattern},
            {"wall_thickness_mm", p.wall_thickness_mm()},
            {"top_thickness_mm", p.top_thickness_mm()},
            {"bottom_thickness_mm", p.bottom_thickness_mm()}}},
          {"printer",
           {{"id", s.printer.id},
            {"name", s.printer.name},
            {"bed_x_mm", s.printer.bed_x_mm},
            {"bed_y_mm", s.printer.bed_y_mm},
            {"max_height_mm", s.printer.max_height_mm},
            {"nozzle_mm", s.printer.nozzle_mm},
            {"pause_gcode", s.printer.pause_gcode}}},
          {"density_profile",
           {{"id", s.density_profile.id},
            {"name", s.density_profile.name},
            {"measured", s.density_profile.measured},
            {"slicer", s.density_profile.slicer},
            {"pattern", s.density_profile.pattern},
            {"points_nominal_percent_fraction", points},
            {"anchor",
             {{"mm", s.density_profile.anchor_mm},
              {"cube_edge_per_mm2", s.density_profile.cube_edge_per_mm2}}}}},
          {"weights",
           {{"lambda_s", s.weights.shape},
            {"lambda_p", s.weights.stability},
            {"lambda_d", s.weights.amplitude}}},
          {"min_infill_percent", s.min_infill_percent},
          {"max_infill_percent", s.max_infill_percent},
          {"margin_limit", s.margin_limit},
          {"cell_mm", s.cell_mm},
          {"lattice_mm", s.lattice_mm},
          {"shell_rules", s.shell_rules},
          {"cut_height_mm", s.cut_height_mm},
          {"peg_enabled", s.peg_enabled}};
}

json upper_json(const UpperRecord& u, const print_model::Material& material,
                const mass::MassProperties& mass) {
  return {{"file", u.file},
          {"height_mm", u.height_mm},
          {"footprint_radius_mm", u.footprint_radius_mm},
          {"footprint_area_mm2", u.footprint_area_mm2},
          {"input_to_upper_offset_mm", vec(u.input_to_upper_offset_mm)},
          {"shift_on_base_mm", vec(u.shift_on_base_mm)},
          {"bounds_min_mm", vec(u.bounds_min_mm)},
          {"bounds_max_mm", vec(u.bounds_max_mm)},
          {"volume_mm3", u.volume_mm3},
          {"shell_volume_mm3", u.shell_volume_mm3},
          {"infill_volume_mm3", u.infill_volume_mm3},
          {"material", material.id},
          {"density_g_cm3", material.printed_density_g_cm3()},
          {"mass", mass_json(mass)}};
}

json base_json(const BaseRecord& b, const print_model::Material& material,
               const mass::MassProperties& mass) {
  json peg = nullptr;
  if (b.peg)
    peg = {{"center_mm", vec(b.peg->center_mm)},
           {"radius_mm", b.peg->radius_mm},
           {"height_mm", b.peg->height_mm},
           {"socket_radius_mm", b.peg->socket_radius_mm},
           {"socket_depth_mm", b.peg->socket_depth_mm}};
  return {{"file", b.file},
          {"a_per_mm", b.shape.a_per_mm},
          {"radius_mm", b.shape.radius_mm},
          {"height_mm", b.shape.height_mm()},
          {"volume_mm3", b.volume_mm3},
          {"infill_percent", b.infill_percent},
          {"material", material.id},
          {"density_g_cm3", material.printed_density_g_cm3()},
          {"mass", mass_json(mass)},
          {"peg", peg}};
}

// The weight pocket: what goes in, where the cavity is (toy frame), and the plate z of L's
// layer that closes it, before which the G-code pauses.
json pocket_json(const std::optional<design::WeightPocket>& pocket, const design::BaseShape& base,
                 const std::string& pause_gcode) {
  if (!pocket) return nullptr;
  const design::WeightPocket& p = *pocket;
  return {{"kind", design::to_string(p.weight.kind)},
          {"name", p.weight.name},
          {"weight_mass_g", p.weight.mass_g()},
          {"item_mass_g", p.weight.item_mass_g},
          {"count", p.weight.count},
          {"diameter_mm", p.weight.diameter_mm},
          {"thickness_mm", p.weight.thickness_mm},
          {"stack_height_mm", p.weight.stack_height_mm()},
          {"weight_center_mm", vec(Vec3(0, 0, p.weight_center_z_mm()))},
          {"wall_mm", p.wall_mm},
          {"cavity",
           {{"radius_mm", p.cavity_radius_mm},
            {"height_mm", p.cavity_height_mm},
            {"bounds_min_mm", vec(Vec3(-p.cavity_radius_mm, -p.cavity_radius_mm, p.bottom_z_mm))},
            {"bounds_max_mm", vec(Vec3(p.cavity_radius_mm, p.cavity_radius_mm, p.top_z_mm()))}}},
          {"closing_plate_z_mm", p.closing_plate_z_mm(base)},
          {"pause_gcode", pause_gcode},
          {"frame", "cavity in the toy frame; L prints flipped, plate z = base height − toy z"}};
}

json result_json(const ResultRecord& r, std::size_t levels) {
  const design::ToyCheck& c = r.check;
  const std::optional<VerdictRecord>& v = r.verdict;
  return {{"verdict", design::to_string(c.balance)},
          {"rights_itself", v ? v->rights_itself : c.rights_itself()},
          {"balance_rights_itself", c.rights_itself()},
          {"headline", v ? json(v->headline) : json(nullptr)},
          {"success_share", v ? json(v->success_share) : json(nullptr)},
          {"min_success", v ? json(v->min_success) : json(nullptr)},
          {"printable_files", r.printable_files},
          {"mass", mass_json(c.whole)},
          {"righting_height_mm", c.righting_height_mm},
          {"margin_mm", c.margin_mm},
          {"margin_ratio", c.margin_ratio},
          {"off_axis_mm", c.off_axis_mm},
          {"lean_deg", c.lean_deg},
          {"lean_per_0_1mm_deg", c.lean_per_0_1mm_deg},
          {"lean_per_0_1mm_glue_deg", c.lean_per_0_1mm_glue_deg},
          {"stability_P", c.stability_term},
          {"shape_S", c.shape_term},
          {"amplitude_D_rad", c.amplitude_term},
          {"swing_amplitude_deg", c.amplitude_deg},
          {"objective", r.objective},
          {"objective_mass_term", r.objective_mass_term},
          {"base_to_upper_mass_ratio", r.base_to_upper_mass_ratio},
          {"certified_gap", r.certified_gap},
          {"rounds", r.rounds},
          {"distinct_levels", levels}};
}

json plate_object_json(const PlateObjectRecord& o) {
  json modifiers = json::array();
  for (const PlateModifierRecord& m : o.modifiers)
    modifiers.push_back({{"name", m.name},
                         {"fill_density_percent", m.fill_density_percent},
                         {"region_file", text_or_null(m.region_file)}});
  return {{"name", o.name},
          {"fill_density_percent", o.fill_density_percent},
          {"region_file", text_or_null(o.region_file)},
          {"toy_to_plate", transform_json(o.toy_to_plate)},
          {"modifiers", modifiers}};
}

json plate_json(const PlateRecord& p) {
  return {{"frame",
           "plate: the bed's corner at the origin, z up, mm; the G-code frame of rolypoly slice"},
          {"bed_mm", json::array({p.bed_x_mm, p.bed_y_mm})},
          {"files", {{"prusa_slicer", p.prusa_slicer_file}, {"cura", p.cura_file}}},
          {"objects", json::array({plate_object_json(p.upper), plate_object_json(p.base)})}};
}

// --- Reading ---------------------------------------------------------------------------

mass::MassProperties read_mass(const Node& n) {
  mass::MassProperties p;
  p.volume_mm3 = n["volume_mm3"].number(0, kHuge);
  p.mass_g = n["mass_g"].number(0, kHuge);
  p.center_of_mass_mm = n["center_of_mass_mm"].vec3();
  p.inertia_g_mm2 = n["inertia_g_mm2"].mat3();
  return p;
}

RigidTransform read_transform(const Node& n) {
  RigidTransform t{n["rotation"].mat3(), n["translation_mm"].vec3()};
  if (!t.is_proper()) n["rotation"].fail("is not a proper rotation (orthonormal, determinant +1)");
  return t;
}

std::string optional_text(const Node& n, const char* key) {
  return n.has_value(key) ? n[key].text() : std::string();
}

InputRecord read_input(const Node& n) {
  InputRecord in;
  in.file = n["file"].text();
  in.units = n["units"].text();
  in.up = n["up"].text();
  if (n.has_value("height_mm")) in.height_mm = n["height_mm"].number(0, kHuge);
  if (n.has_value("scale")) in.scale = n["scale"].number(0, kHuge);
  in.scale_to_mm = n["scale_to_mm"].number(0, kHuge);
  const Node v = n["validation"];
  in.input_triangles = v["input_triangles"].count();
  in.triangles = v["triangles"].count();
  in.shells = v["shells"].count();
  const Node defects = v["defects"];
  for (std::size_t i = 0; i < defects.size(); ++i) {
    const Node d = defects.item(i);
    in.defects.push_back(
        {d["kind"].text(), d["count"].count(), d["where"].text(), d["repaired"].boolean()});
  }
  const Node repairs = v["repairs"];
  for (std::size_t i = 0; i < repairs.size(); ++i) in.repairs.push_back(repairs.item(i).text());
  return in;
}

// The numbers read with the bounds the material profiles have (print_model/profiles.cpp); 0 is
// "not stated" where a profile may leave a figure out.
print_model::Material read_material(const Node& n) {
  print_model::Material m;
  m.id = n["id"].text();
  m.name = n["name"].text();
  m.density_g_cm3 = n["density_g_cm3"].number(0.01, 30);
  m.extrusion_multiplier = n["extrusion_multiplier"].number(0.2, 2.0);
  m.filament_type = n["filament_type"].text();
  m.nozzle_temperature_c = n["nozzle_temperature_c"].number(0, 450);
  m.first_layer_nozzle_temperature_c = n["first_layer_nozzle_temperature_c"].number(0, 450);
  m.bed_temperature_c = n["bed_temperature_c"].number(0, 150);
  m.first_layer_bed_temperature_c = n["first_layer_bed_temperature_c"].number(0, 150);
  m.max_volumetric_speed_mm3_s = n["max_volumetric_speed_mm3_s"].number(0, 100);
  m.abrasive = n["abrasive"].boolean();
  m.min_nozzle_mm = n["min_nozzle_mm"].number(0, 2);
  m.density_holds_at_nozzle_c = n["density_holds_at_nozzle_c"].number(0, 450);
  m.base_candidate = n["base_candidate"].boolean();
  m.density_source = n["density_source"].text();
  m.print_note = n["print_note"].text();
  if (m.printed_density_g_cm3() > 25.0) n.fail("is denser than 25 g/cm³ as printed");
  return m;
}

design::MaterialTrial read_trial(const Node& n) {
  design::MaterialTrial t;
  t.material.id = n["material"].text();
  t.designed = n["designed"].boolean();
  if (!t.designed) {
    t.failure = n["failure"].text();
    return t;
  }
  t.fit.objective = n["objective"].number();
  t.fit.mass_ratio = n["mass_term"].number();
  t.fit.real_mass_ratio = n["real_mass_ratio"].number();
  t.margin_limit = n["margin_limit"].number(0, 1);
  t.check.balance =
      n["rights_itself"].boolean() ? design::Balance::kRightsItself : design::Balance::kFalls;
  t.check.amplitude_deg = n["amplitude_deg"].number();
  t.check.margin_mm = n["margin_mm"].number();
  t.check.margin_ratio = n["margin_ratio"].number();
  t.check.lean_per_0_1mm_deg = n["lean_per_0_1mm_deg"].number();
  t.check.lean_per_0_1mm_glue_deg = n["lean_per_0_1mm_glue_deg"].number();
  t.check.base.mass_g = n["base_mass_g"].number(0, kHuge);
  t.check.upper.mass_g = n["upper_mass_g"].number(0, kHuge);
  return t;
}

std::size_t trial_index(const design::BaseMaterialChoice& c, const Node& id) {
  const std::string material = id.text();
  for (std::size_t i = 0; i < c.trials.size(); ++i)
    if (c.trials[i].material.id == material) return i;
  id.fail("names \"" + material + "\", which is none of the trials");
}

design::BaseMaterialChoice read_choice(const Node& n) {
  design::BaseMaterialChoice c;
  const Node trials = n["trials"];
  for (std::size_t i = 0; i < trials.size(); ++i) c.trials.push_back(read_trial(trials.item(i)));
  c.chosen = trial_index(c, n["chosen"]);
  if (n.has_value("reference")) c.reference = trial_index(c, n["reference"]);
  if (n.has_value("gain_against_reference")) {
    const Node g = n["gain_against_reference"];
    c.gain = design::MaterialGain{g["objective"].number(),
                                  g["amplitude_deg"].number(),
                                  g["margin_mm"].number(),
                                  g["lean_per_0_1mm_deg"].number(),
                                  g["lean_per_0_1mm_glue_deg"].number(),
                                  g["base_mass_g"].number()};
  }
  return c;
}

SettingsRecord read_settings(const Node& n) {
  SettingsRecord s;
  s.material = read_material(n["materials"]["upper"]);
  s.base_material = read_material(n["materials"]["base"]);
  if (n.has_value("base_material_choice"))
    s.base_material_choice = read_choice(n["base_material_choice"]);
  const Node p = n["print"];
  s.print.id = p["id"].text();
  s.print.name = p["name"].text();
  s.print.nozzle_mm = p["nozzle_mm"].number(0.05, 5);
  s.print.line_width_mm = p["line_width_mm"].number(0.05, 5);
  s.print.layer_height_mm = p["layer_height_mm"].number(0.01, 2);
  if (p.has_value("first_layer_height_mm"))
    s.print.first_layer_height_mm = p["first_layer_height_mm"].number(0.01, 2);
  s.print.perimeters = p["perimeters"].int32(0, 100);
  s.print.top_layers = p["top_layers"].int32(0, 1000);
  s.print.bottom_layers = p["bottom_layers"].int32(0, 1000);
  s.print.infill_pattern = p["infill_pattern"].text();
  const Node q = n["printer"];
  s.printer.id = q["id"].text();
  s.printer.name = q["name"].text();
  s.printer.bed_x_mm = q["bed_x_mm"].number(1, 1e5);
  s.printer.bed_y_mm = q["bed_y_mm"].number(1, 1e5);
  s.printer.max_height_mm = q["max_height_mm"].number(1, 1e5);
  s.printer.nozzle_mm = q["nozzle_mm"].number(0.05, 5);
  s.printer.pause_gcode = q["pause_gcode"].text();
  const Node d = n["density_profile"];
  s.density_profile.id = d["id"].text();
  s.density_profile.name = d["name"].text();
  s.density_profile.measured = d["measured"].boolean();
  s.density_profile.slicer = d["slicer"].text();
  s.density_profile.pattern = d["pattern"].text();
  const Node points = d["points_nominal_percent_fraction"];
  for (std::size_t i = 0; i < points.size(); ++i)
    s.density_profile.points.emplace_back(points.item(i).item(0).number(0, 100),
                                          points.item(i).item(1).number(0, 1));
  if (d.has("anchor")) {  // records before the anchors were modelled have none
    s.density_profile.anchor_mm = d["anchor"]["mm"].number(0, 1);
    s.density_profile.cube_edge_per_mm2 = d["anchor"]["cube_edge_per_mm2"].number(0, 10);
  }
  const Node w = n["weights"];
  s.weights = {w["lambda_s"].number(0, kHuge), w["lambda_p"].number(0, kHuge),
               w["lambda_d"].number(0, kHuge)};
  s.min_infill_percent = n["min_infill_percent"].number(0, 100);
  s.max_infill_percent = n["max_infill_percent"].number(0, 100);
  s.margin_limit = n["margin_limit"].number(0, 1);
  s.cell_mm = n["cell_mm"].number(0, kHuge);
  s.lattice_mm = n["lattice_mm"].number(0, kHuge);
  s.shell_rules = optional_text(n, "shell_rules");
  s.cut_height_mm = n["cut_height_mm"].number(0, kHuge);
  s.peg_enabled = n["peg_enabled"].boolean();
  return s;
}

UpperRecord read_upper(const Node& n) {
  UpperRecord u;
  u.file = n["file"].text();
  u.height_mm = n["height_mm"].number(0, kHuge);
  u.footprint_radius_mm = n["footprint_radius_mm"].number(0, kHuge);
  u.footprint_area_mm2 = n["footprint_area_mm2"].number(0, kHuge);
  u.input_to_upper_offset_mm = n["input_to_upper_offset_mm"].vec3();
  u.shift_on_base_mm = n["shift_on_base_mm"].vec2();
  u.bounds_min_mm = n["bounds_min_mm"].vec3();
  u.bounds_max_mm = n["bounds_max_mm"].vec3();
  u.volume_mm3 = n["volume_mm3"].number(0, kHuge);
  u.shell_volume_mm3 = n["shell_volume_mm3"].number(0, kHuge);
  u.infill_volume_mm3 = n["infill_volume_mm3"].number(0, kHuge);
  return u;
}

BaseRecord read_base(const Node& n) {
  BaseRecord b;
  b.file = n["file"].text();
  b.shape.a_per_mm = n["a_per_mm"].number(1e-9, kHuge);
  b.shape.radius_mm = n["radius_mm"].number(1e-6, kHuge);
  b.volume_mm3 = n["volume_mm3"].number(0, kHuge);
  b.infill_percent = n["infill_percent"].number(0, 100);
  if (n.has_value("peg")) {
    const Node p = n["peg"];
    b.peg = PegRecord{p["center_mm"].vec2(), p["radius_mm"].number(0, kHuge),
                      p["height_mm"].number(0, kHuge), p["socket_radius_mm"].number(0, kHuge),
                      p["socket_depth_mm"].number(0, kHuge)};
  }
  return b;
}

design::WeightPocket read_pocket(const Node& n) {
  design::WeightPocket p;
  const std::string kind = n["kind"].text();
  if (kind != design::to_string(design::WeightKind::kSteelBall) &&
      kind != design::to_string(design::WeightKind::kCoins))
    n["kind"].fail("is \"" + kind + "\", neither steel-ball nor coins");
  p.weight.kind = kind == design::to_string(design::WeightKind::kCoins)
                      ? design::WeightKind::kCoins
                      : design::WeightKind::kSteelBall;
  p.weight.name = n["name"].text();
  p.weight.item_mass_g = n["item_mass_g"].number(1e-6, 1e5);
  p.weight.count = n["count"].int32(1, 100);
  p.weight.diameter_mm = n["diameter_mm"].number(1e-6, kHuge);
  p.weight.thickness_mm = n["thickness_mm"].number(1e-6, kHuge);
  p.wall_mm = n["wall_mm"].number(0, kHuge);
  const Node c = n["cavity"];
  p.cavity_radius_mm = c["radius_mm"].number(1e-6, kHuge);
  p.cavity_height_mm = c["height_mm"].number(1e-6, kHuge);
  p.bottom_z_mm = c["bounds_min_mm"].vec3().z();
  return p;
}

ResultRecord read_result(const Node& n, const Node& upper, const Node& base) {
  ResultRecord r;
  design::ToyCheck& c = r.check;
  const std::string verdict = n["verdict"].text();
  bool known = false;
  for (design::Balance b :
       {design::Balance::kRightsItself, design::Balance::kLimit, design::Balance::kFalls})
    if (verdict == design::to_string(b)) c.balance = b, known = true;
  if (!known) n["verdict"].fail("is \"" + verdict + "\", not a verdict rolypoly writes");
  c.whole = read_mass(n["mass"]);
  c.upper = read_mass(upper["mass"]);
  c.base = read_mass(base["mass"]);
  c.righting_height_mm = n["righting_height_mm"].number();
  c.margin_mm = n["margin_mm"].number();
  c.margin_ratio = n["margin_ratio"].number();
  c.off_axis_mm = n["off_axis_mm"].number(0, kHuge);
  c.lean_deg = n["lean_deg"].number();
  c.lean_per_0_1mm_deg = n["lean_per_0_1mm_deg"].number();
  c.lean_per_0_1mm_glue_deg = n["lean_per_0_1mm_glue_deg"].number();
  c.stability_term = n["stability_P"].number();
  c.shape_term = n["shape_S"].number();
  c.amplitude_term = n["amplitude_D_rad"].number();
  c.amplitude_deg = n["swing_amplitude_deg"].number();
  r.objective = n["objective"].number();
  r.objective_mass_term = n["objective_mass_term"].number();
  r.base_to_upper_mass_ratio = n["base_to_upper_mass_ratio"].number();
  r.certified_gap = n["certified_gap"].number();
  r.rounds = n["rounds"].int32(0, 1000000);
  if (n.has_value("headline")) {
    VerdictRecord v;
    v.rights_itself = n["rights_itself"].boolean();
    v.headline = n["headline"].text();
    v.success_share = n["success_share"].number(0, 1);
    v.min_success = n["min_success"].number(0, 1);
    r.verdict = v;
  }
  if (n.has("printable_files")) r.printable_files = n["printable_files"].boolean();
  return r;
}

mass::Grid read_grid(const Node& n) {
  mass::Grid g;
  g.origin = n["origin_mm"].vec3();
  g.cell_mm = n["cell_mm"].number(1e-3, kHuge);
  g.nx = n["nx"].int32(1, 100000);
  g.ny = n["ny"].int32(1, 100000);
  g.nz = n["nz"].int32(1, 100000);
  if (static_cast<double>(g.nx) * g.ny * g.nz > 1e8) n.fail("has more than 10⁸ cells");
  return g;
}

RegionRecord read_region(const Node& n, long cells) {
  RegionRecord r;
  r.nominal_percent = n["nominal_infill_percent"].number(0, 100);
  r.fraction = n["volume_fraction"].number(0, 1);
  r.infill_volume_mm3 = n["infill_volume_mm3"].number(0, kHuge);
  if (n.has("anchor_mm3")) r.anchor_mm3 = n["anchor_mm3"].number(-kHuge, kHuge);
  const Node c = n["cells"];
  r.cells.reserve(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Node cell = c.item(i);
    const std::int64_t v = cell.integer(std::numeric_limits<std::int64_t>::min(),
                                        std::numeric_limits<std::int64_t>::max());
    if (v < 0 || v >= cells) cell.fail(fmt::format("is cell {}, off the {}-cell grid", v, cells));
    r.cells.push_back(static_cast<int>(v));
  }
  r.file = optional_text(n, "file");
  return r;
}

PlateObjectRecord read_plate_object(const Node& n) {
  PlateObjectRecord o;
  o.name = n["name"].text();
  o.fill_density_percent = n["fill_density_percent"].number(0, 100);
  o.region_file = optional_text(n, "region_file");
  o.toy_to_plate = read_transform(n["toy_to_plate"]);
  const Node m = n["modifiers"];
  for (std::size_t i = 0; i < m.size(); ++i)
    o.modifiers.push_back({m.item(i)["name"].text(),
                           m.item(i)["fill_density_percent"].number(0, 100),
                           optional_text(m.item(i), "region_file")});
  return o;
}

PlateRecord read_plate(const Node& n) {
  PlateRecord p;
  const Node bed = n["bed_mm"];
  p.bed_x_mm = bed.item(0).number(1, 1e5);
  p.bed_y_mm = bed.item(1).number(1, 1e5);
  p.prusa_slicer_file = n["files"]["prusa_slicer"].text();
  p.cura_file = n["files"]["cura"].text();
  bool have_upper = false, have_base = false;
  const Node objects = n["objects"];
  for (std::size_t i = 0; i < objects.size(); ++i) {
    PlateObjectRecord o = read_plate_object(objects.item(i));
    if (o.name == "upper")
      p.upper = std::move(o), have_upper = true;
    else if (o.name == "base")
      p.base = std::move(o), have_base = true;
  }
  if (!have_upper || !have_base) objects.fail("lacks the upper or the base object");
  return p;
}

DesignRecord read_record(const Node& d) {
  DesignRecord r;
  r.tool_version = d["tool"]["version"].text();
  r.input = read_input(d["input"]);
  r.settings = read_settings(d["settings"]);
  r.upper = read_upper(d["upper"]);
  r.base = read_base(d["base"]);
  if (d.has_value("weight_pocket")) r.weight_pocket = read_pocket(d["weight_pocket"]);
  r.grid = read_grid(d["grid"]);
  const long cells = static_cast<long>(r.grid.size());
  const Node regions = d["regions"];
  for (std::size_t i = 0; i < regions.size(); ++i)
    r.regions.push_back(read_region(regions.item(i), cells));
  r.result = read_result(d["result"], d["upper"], d["base"]);
  const Node notes = d["notes"];
  for (std::size_t i = 0; i < notes.size(); ++i) r.notes.push_back(notes.item(i).text());
  if (d.has_value("alignment")) {
    const Node a = d["alignment"];
    r.alignment.kind = a["kind"].text();
    if (r.alignment.kind != "peg" && r.alignment.kind != "jig" && r.alignment.kind != "none")
      a["kind"].fail("is \"" + r.alignment.kind + "\", not peg, jig or none");
    if (a.has_value("play_mm")) r.alignment.play_mm = a["play_mm"].number(0, kHuge);
    if (a.has_value("file")) r.alignment.file = a["file"].text();
  }
  if (d.has_value("files")) {
    const Node files = d["files"];
    for (std::size_t i = 0; i < files.size(); ++i) r.files.push_back(files.item(i).text());
  }
  if (d.has_value("plate")) r.plate = read_plate(d["plate"]);
  return r;
}

}  // namespace

PartMass base_plastic(const DesignRecord& r) {
  const mass::MassProperties& b = r.result.check.base;
  PartMass plastic{b.mass_g, b.center_of_mass_mm};
  if (r.weight_pocket) {
    const mass::Moments w = design::weight_moments(*r.weight_pocket);
    plastic.mass_g = b.mass_g - w.zeroth;
    if (plastic.mass_g > 0)
      plastic.center_of_mass_mm = (b.mass_g * b.center_of_mass_mm - w.first) / plastic.mass_g;
  }
  return plastic;
}

json to_json(const DesignRecord& r) {
  json doc = {
      {"format_version", r.format_version},
      {"tool", {{"name", "rolypoly"}, {"version", r.tool_version}}},
      {"frame", "toy: z up, floor z = 0, the base's vertex at the origin, units mm"},
      {"input", input_json(r.input)},
      {"settings", settings_json(r.settings)},
      {"upper", upper_json(r.upper, r.settings.material, r.result.check.upper)},
      {"base", base_json(r.base, r.settings.base_material, r.result.check.base)},
      {"weight_pocket", pocket_json(r.weight_pocket, r.base.shape, r.settings.printer.pause_gcode)},
      {"grid",
       {{"origin_mm", vec(r.grid.origin)},
        {"cell_mm", r.grid.cell_mm},
        {"nx", r.grid.nx},
        {"ny", r.grid.ny},
        {"nz", r.grid.nz},
        {"index", "i + nx * (j + ny * k)"}}},
      {"result", result_json(r.result, r.regions.size())},
      {"notes", r.notes},
      {"alignment",
       {{"kind", r.alignment.kind},
        {"play_mm", r.alignment.play_mm ? json(*r.alignment.play_mm) : json(nullptr)},
        {"file", text_or_null(r.alignment.file)}}},
      {"files", r.files},
  };
  json regions = json::array();
  for (const RegionRecord& level : r.regions)
    regions.push_back({{"nominal_infill_percent", level.nominal_percent},
                       {"volume_fraction", level.fraction},
                       {"infill_volume_mm3", level.infill_volume_mm3},
                       {"anchor_mm3", level.anchor_mm3},
                       {"cells", level.cells},
                       {"file", text_or_null(level.file)}});
  doc["regions"] = std::move(regions);
  if (r.plate) doc["plate"] = plate_json(*r.plate);
  return doc;
}

Result<DesignRecord> parse_design_record(std::string_view json_text, std::string_view name) {
  const std::string where(name);
  const json doc = json::parse(json_text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded())
    return make_error(ErrorCode::kParse,
                      "not JSON: not a rolypoly design record (design.json); give the "
                      "design.json that rolypoly design wrote",
                      where);
  if (!doc.is_object() || !doc.contains("tool") || !doc.contains("settings"))
    return make_error(ErrorCode::kParse,
                      "not a rolypoly design record (design.json): it has no \"tool\" and "
                      "\"settings\"",
                      where);
  const json* version = doc.contains("format_version") ? &doc.at("format_version") : nullptr;
  if (version == nullptr || !version->is_number_integer() ||
      version->get<std::int64_t>() != kFormatVersion) {
    const std::string written_by = doc.at("tool").is_object() &&
                                           doc.at("tool").contains("version") &&
                                           doc.at("tool").at("version").is_string()
                                       ? doc.at("tool").at("version").get<std::string>()
                                       : std::string("an unknown version");
    const std::string format = version == nullptr ? std::string("1") : version->dump();
    return make_error(ErrorCode::kUnsupported,
                      fmt::format("a design record of format {} (written by rolypoly {}); this "
                                  "rolypoly {} reads format {}: run rolypoly design again",
                                  format, written_by, ROLYPOLY_VERSION, kFormatVersion),
                      where);
  }
  try {
    return read_record(Node(doc, ""));
  } catch (const FieldError& e) {
    return make_error(ErrorCode::kParse, fmt::format("design record (design.json): {}", e.what()),
                      where);
  } catch (const json::exception& e) {
    return make_error(ErrorCode::kParse, fmt::format("design record (design.json): {}", e.what()),
                      where);
  }
}

Result<DesignRecord> read_design_record(const std::filesystem::path& path) {
  Result<std::string> text = read_file_bytes(path, std::uint64_t{1} << 28);
  if (!text) return text.error();
  return parse_design_record(*text, path.string());
}

Status write_design_record(const DesignRecord& record, const std::filesystem::path& path) {
  return write_file_atomically(path, to_json(record).dump(2) + "\n");
}

std::string design_hash(const DesignRecord& record) {
  Fnv1a64 hash;
  hash.add(to_json(record).dump());
  return hash.text();
}

}  // namespace rolypoly::record
