#include "slicer/cura_project.h"

#include <fmt/format.h>

#include <cmath>
#include <iterator>

#include "slicer/slicer_settings.h"
#include "threemf/zip_archive.h"
#include "xml_text.h"

namespace rolypoly::slicer {
namespace {

using detail::xml_escaped;

struct CuraObject {
  std::string name;
  mesh::TriangleMesh mesh;
  Settings settings;
};

Status check_mesh(const mesh::TriangleMesh& m, std::string_view name) {
  if (m.empty())
    return make_error(ErrorCode::kInvalidArgument, fmt::format("object {} has no triangles", name));
  for (const Vec3& p : m.vertices)
    if (!p.allFinite())
      return make_error(ErrorCode::kInvalidArgument,
                        fmt::format("a vertex of {} is not finite", name));
  for (const mesh::Triangle& t : m.triangles)
    for (std::uint32_t i : t)
      if (i >= m.vertices.size())
        return make_error(ErrorCode::kInvalidArgument,
                          fmt::format("a triangle of {} indexes past its vertices", name));
  return ok_status();
}

Result<std::vector<CuraObject>> cura_objects(const Plate& plate) {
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
// each part needs (a comment, and rolypoly:material metadata a reader can show).
std::string xml_material_note(const Plate& plate) {
  if (!plate.carries_materials()) return "";
  std::string out;
  for (const PlateObject& o : plate.objects) {
    if (!o.material) continue;
    const print_model::Material& m = *o.material;
    const std::string text = fmt::format(
        "{}: {} ({} g/cm³, flow {} %{}{})", o.name, m.name, number_text(m.density_g_cm3),
        number_text(std::round(1e4 * 100 * m.extrusion_multiplier) / 1e4),
        m.nozzle_temperature_c > 0
            ? fmt::format(", nozzle {} °C", number_text(m.nozzle_temperature_c))
            : "",
        m.abrasive ? ", abrasive: hardened nozzle" : "");
    out += " <metadata name=\"rolypoly:material_" + xml_escaped(o.name) + "\">" +
           xml_escaped(text) + "</metadata>\n";
  }
  if (plate.parts_differ_in_material())
    out +=
        " <!-- The parts use different filaments. Cura sets the flow per object (material_flow, "
        "below) but temperature and density per extruder: print each part on its own with its "
        "filament loaded and its temperature set (see the rolypoly:material_* entries). -->\n";
  return out;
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
  std::string out;
  auto it = std::back_inserter(out);
  fmt::format_to(it, R"(<?xml version="1.0" encoding="UTF-8"?>
<model unit="millimeter" xml:lang="en-US" xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02" xmlns:cura="http://software.ultimaker.com/xml/cura/3mf/2015/10">
 <metadata name="Application">rolypoly {}</metadata>
 <metadata name="rolypoly:layer_height_mm">{}</metadata>
{} <resources>
)",
                 ROLYPOLY_VERSION, number_text(plate.print.layer_height_mm),
                 xml_material_note(plate));
  for (std::size_t i = 0; i < objects->size(); ++i) {
    const CuraObject& o = (*objects)[i];
    if (Status s = check_mesh(o.mesh, o.name); !s) return s.error();
    fmt::format_to(it, "  <object id=\"{}\" name=\"{}\" type=\"model\">\n   <metadatagroup>\n",
                   i + 1, xml_escaped(o.name));
    for (const auto& [key, value] : o.settings)
      fmt::format_to(
          it, "    <metadata name=\"cura:{}\" preserve=\"true\" type=\"xs:string\">{}</metadata>\n",
          xml_escaped(key), xml_escaped(value));
    out += "   </metadatagroup>\n   <mesh>\n    <vertices>\n";
    detail::append_vertices(out, o.mesh);
    out += "    </vertices>\n    <triangles>\n";
    detail::append_triangles(out, o.mesh, 0);
    out += "    </triangles>\n   </mesh>\n  </object>\n";
  }
  out += " </resources>\n <build>\n";
  for (std::size_t i = 0; i < objects->size(); ++i)
    fmt::format_to(it, "  <item objectid=\"{}\" transform=\"1 0 0 0 1 0 0 0 1 0 0 0\"/>\n", i + 1);
  out += " </build>\n</model>\n";
  return out;
}

Result<std::string> cura_project_bytes(const Plate& plate) {
  Result<std::string> model = cura_model_xml(plate);
  if (!model) return model.error();
  return threemf::build_zip({{"[Content_Types].xml", std::string(detail::kContentTypesXml)},
                             {"_rels/.rels", std::string(detail::kRelationshipsXml)},
                             {"3D/3dmodel.model", std::move(*model)}});
}

}  // namespace rolypoly::slicer
