#include "slicer/cura_project.h"

#include <fmt/format.h>

#include <cmath>

#include "slicer/slicer_settings.h"
#include "threemf/package_writer.h"

namespace rolypoly::slicer {
namespace {

struct CuraObject {
  std::string name;
  mesh::TriangleMesh mesh;
  Settings settings;
};

// A part's box places its infill meshes' anchors: every part must have triangles on vertices
// it has before any is measured.
Status check_part_meshes(const Plate& plate) {
  for (const PlateObject& o : plate.objects) {
    if (o.mesh.triangles.empty())
      return make_error(ErrorCode::kInvalidArgument,
                        fmt::format("the plate's {} part has no triangles", o.name));
    for (const mesh::Triangle& t : o.mesh.triangles)
      for (const std::uint32_t v : t)
        if (v >= o.mesh.vertices.size())
          return make_error(ErrorCode::kInvalidArgument,
                            fmt::format("the plate's {} part has a triangle on vertex {} of {}",
                                        o.name, v, o.mesh.vertices.size()));
  }
  return ok_status();
}

Result<std::vector<CuraObject>> cura_objects(const Plate& plate) {
  if (Status s = check_part_meshes(plate); !s) return s.error();
  std::vector<CuraObject> objects;
  // Each part's flow for its filament (docs/materials.md), on its infill meshes too.
  auto add_flow = [&](Settings& s, const PlateObject& o) {
    if (!plate.carries_materials() || !o.material) return;
    for (auto& kv : cura_flow_settings(*o.material, CuraReader::kCuraApp)) s.push_back(kv);
  };
  for (const PlateObject& o : plate.objects) {
    Result<Settings> s = cura_mesh_settings(plate.print, o.fill_percent, CuraReader::kCuraApp);
    if (!s) return s.error();
    add_flow(*s, o);
    objects.push_back({o.name, o.mesh, std::move(*s)});
  }
  for (const PlateObject& o : plate.objects) {
    const mesh::BoundingBox box = mesh::bounding_box(o.mesh);
    for (const Modifier& m : o.modifiers) {
      if (m.mesh.empty()) continue;
      Result<Settings> s =
          cura_infill_mesh_settings(plate.print, m.nominal_percent, CuraReader::kCuraApp);
      if (!s) return s.error();
      add_flow(*s, o);
      objects.push_back({o.name + " " + m.name, anchored_to_bed(m.mesh, box), std::move(*s)});
    }
  }
  return objects;
}

// Cura keeps temperature and density per extruder, not per mesh: the file says which filament
// each part needs (rolypoly:material metadata a reader can show, and a comment).
void add_material_note(const Plate& plate, threemf::Model& model) {
  if (!plate.carries_materials()) return;
  for (const PlateObject& o : plate.objects) {
    if (!o.material) continue;
    const print_model::Material& m = *o.material;
    model.metadata.push_back(
        {"rolypoly:material_" + o.name,
         fmt::format("{}: {} ({} g/cm³, flow {} %{}{})", o.name, m.name,
                     number_text(m.density_g_cm3),
                     number_text(std::round(1e4 * 100 * m.extrusion_multiplier) / 1e4),
                     m.nozzle_temperature_c > 0
                         ? fmt::format(", nozzle {} °C", number_text(m.nozzle_temperature_c))
                         : "",
                     m.abrasive ? ", abrasive: hardened nozzle" : "")});
  }
  if (plate.parts_differ_in_material())
    model.comment =
        "The parts use different filaments. Cura sets the flow per object (material_flow, "
        "below) but temperature and density per extruder: print each part on its own with its "
        "filament loaded and its temperature set (see the rolypoly:material_* entries).";
}

}  // namespace

mesh::TriangleMesh anchored_to_bed(const mesh::TriangleMesh& modifier,
                                   const mesh::BoundingBox& part_box) {
  mesh::TriangleMesh out = modifier;
  const auto n = static_cast<std::uint32_t>(out.vertices.size());
  const double s = 0.5;
  const Vec3 o(part_box.min.x(), part_box.min.y() - 2.0 - s, 0.0);
  out.vertices.push_back(o);
  out.vertices.push_back(o + Vec3(s, 0, 0));
  out.vertices.push_back(o + Vec3(0, s, 0));
  out.vertices.push_back(o + Vec3(0, 0, s));
  // Outward (counter-clockwise from outside): bottom faces −z.
  out.triangles.push_back({n, n + 2, n + 1});
  out.triangles.push_back({n, n + 1, n + 3});
  out.triangles.push_back({n, n + 3, n + 2});
  out.triangles.push_back({n + 1, n + 2, n + 3});
  return out;
}

Result<std::string> cura_model_xml(const Plate& plate) {
  if (plate.objects.empty())
    return make_error(ErrorCode::kInvalidArgument, "a 3MF file needs at least one object");
  Result<std::vector<CuraObject>> objects = cura_objects(plate);
  if (!objects) return objects.error();
  threemf::Model model;
  model.namespaces = {{"cura", "http://software.ultimaker.com/xml/cura/3mf/2015/10"}};
  model.metadata = {{"rolypoly:layer_height_mm", number_text(plate.print.layer_height_mm)}};
  add_material_note(plate, model);
  for (const CuraObject& o : *objects) {
    threemf::ModelObject object{o.name, {{o.name, &o.mesh}}, {}};
    for (const auto& [key, value] : o.settings) object.metadata.push_back({"cura:" + key, value});
    model.objects.push_back(std::move(object));
  }
  model.item_identity_transform = true;
  return threemf::model_part_xml(model);
}

Result<std::string> cura_project_bytes(const Plate& plate) {
  Result<std::string> model = cura_model_xml(plate);
  if (!model) return model.error();
  return threemf::package_bytes(std::move(*model));
}

}  // namespace rolypoly::slicer
