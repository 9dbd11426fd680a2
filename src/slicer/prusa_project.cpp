#include "slicer/prusa_project.h"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <iterator>
#include <vector>

#include "slicer/slicer_settings.h"
#include "threemf/package_writer.h"
#include "threemf/xml_escape.h"

namespace rolypoly::slicer {
namespace {

using threemf::xml_escaped;

// One volume of an object: its mesh and its place in the object's triangle list.
struct VolumeRef {
  const mesh::TriangleMesh* mesh;
  std::string name;
  bool modifier;
  double fill_percent;
};

std::vector<VolumeRef> volumes_of(const PlateObject& o) {
  std::vector<VolumeRef> v{{&o.mesh, o.name, false, o.fill_percent}};
  for (const Modifier& m : o.modifiers)
    if (!m.mesh.empty()) v.push_back({&m.mesh, m.name, true, m.nominal_percent});
  return v;
}

// The plate as 3MF objects, each holding its part and its modifiers (volumes_of).
threemf::Model prusa_model(const Plate& plate) {
  threemf::Model model;
  model.namespaces = {{"slic3rpe", "http://schemas.slic3r.org/3mf/2017/06"}};
  model.metadata = {{"slic3rpe:Version3mf", "1"}};
  for (const PlateObject& o : plate.objects) {
    threemf::ModelObject object{o.name, {}, {}};
    for (const VolumeRef& v : volumes_of(o)) object.volumes.push_back({v.name, v.mesh});
    model.objects.push_back(std::move(object));
  }
  model.item_identity_transform = true;
  model.item_printable = true;
  return model;
}

}  // namespace

Result<std::string> prusa_model_xml(const Plate& plate) {
  return threemf::model_part_xml(prusa_model(plate));
}

Result<std::string> prusa_config_xml(const Plate& plate) {
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<config>\n";
  auto it = std::back_inserter(out);
  auto metadata = [&](std::string_view type, std::string_view key, std::string_view value,
                      std::string_view indent) {
    fmt::format_to(it, "{}<metadata type=\"{}\" key=\"{}\" value=\"{}\"/>\n", indent, type,
                   xml_escaped(key), xml_escaped(value));
  };
  for (std::size_t i = 0; i < plate.objects.size(); ++i) {
    const PlateObject& o = plate.objects[i];
    Result<Settings> settings = prusa_object_settings(plate.print, o.fill_percent);
    if (!settings) return settings.error();
    fmt::format_to(it, " <object id=\"{}\" instances_count=\"1\">\n", i + 1);
    metadata("object", "name", o.name, "  ");
    if (plate.parts_differ_in_material())
      metadata("object", "extruder", std::to_string(prusa_object_extruder(plate, i)), "  ");
    for (const auto& [key, value] : *settings) metadata("object", key, value, "  ");
    std::size_t first = 0;
    for (const VolumeRef& v : volumes_of(o)) {
      const std::size_t last = first + v.mesh->triangles.size() - 1;  // inclusive
      fmt::format_to(it, "  <volume firstid=\"{}\" lastid=\"{}\">\n", first, last);
      metadata("volume", "name", v.name, "   ");
      // Exactly this string: any other silently turns the modifier into a printed part.
      metadata("volume", "volume_type", v.modifier ? "ParameterModifier" : "ModelPart", "   ");
      if (v.modifier)
        for (const auto& [key, value] : prusa_modifier_settings(v.fill_percent))
          metadata("volume", key, value, "   ");
      out += "  </volume>\n";
      first = last + 1;
    }
    out += " </object>\n";
  }
  out += "</config>\n";
  return out;
}

int prusa_object_extruder(const Plate& plate, std::size_t object) {
  assert(object < plate.objects.size());
  if (!plate.parts_differ_in_material()) return 1;
  // One extruder per distinct filament, in the order the objects first use them.
  std::vector<std::string> seen;
  for (std::size_t i = 0; i <= object; ++i) {
    const std::string id = plate.objects[i].material ? plate.objects[i].material->id : "";
    if (std::find(seen.begin(), seen.end(), id) == seen.end()) seen.push_back(id);
  }
  const std::string mine = plate.objects[object].material ? plate.objects[object].material->id : "";
  return static_cast<int>(std::find(seen.begin(), seen.end(), mine) - seen.begin()) + 1;
}

std::optional<std::string> prusa_project_config(const Plate& plate) {
  if (!plate.carries_materials()) return std::nullopt;
  // The extruders' filaments, in extruder order.
  std::vector<print_model::Material> filaments;
  for (std::size_t i = 0; i < plate.objects.size(); ++i) {
    const int e = prusa_object_extruder(plate, i);
    if (static_cast<int>(filaments.size()) < e && plate.objects[i].material)
      filaments.push_back(*plate.objects[i].material);
  }
  if (filaments.empty()) return std::nullopt;
  auto per_extruder = [&](auto value, const char* separator) {
    std::string out;
    for (std::size_t i = 0; i < filaments.size(); ++i) {
      if (i) out += separator;
      out += value(filaments[i]);
    }
    return out;
  };
  auto all_stated = [&](double print_model::Material::*field) {
    return std::all_of(filaments.begin(), filaments.end(),
                       [&](const print_model::Material& m) { return m.*field > 0; });
  };
  auto number = [](double print_model::Material::*field) {
    return [field](const print_model::Material& m) { return number_text(m.*field); };
  };
  // A quoted string in PrusaSlicer's config syntax: backslash escapes, \n for a new line.
  auto quoted = [](const std::string& text) {
    std::string out = "\"";
    for (char c : text) {
      if (c == '\\' || c == '"') out += '\\';
      if (c == '\n') {
        out += "\\n";
        continue;
      }
      out += c;
    }
    return out + "\"";
  };
  std::string out = fmt::format(
      "; rolypoly {}: one extruder per filament of the toy's parts (docs/materials.md)\n",
      ROLYPOLY_VERSION);
  auto line = [&](std::string_view key, const std::string& value) {
    fmt::format_to(std::back_inserter(out), "; {} = {}\n", key, value);
  };
  const std::string w = number_text(plate.printer.bed_x_mm),
                    d = number_text(plate.printer.bed_y_mm);
  line("bed_shape", fmt::format("0x0,{0}x0,{0}x{1},0x{1}", w, d));
  // PrusaSlicer's own default first layer is 0.35 mm; the layer model prints the profile's.
  line("first_layer_height", number_text(plate.print.first_layer_height()));
  if (plate.printer.max_height_mm > 0)
    line("max_print_height", number_text(plate.printer.max_height_mm));
  line("nozzle_diameter",
       per_extruder(
           [&](const print_model::Material&) { return number_text(plate.print.nozzle_mm); }, ","));
  line("filament_density", per_extruder(number(&print_model::Material::density_g_cm3), ","));
  line("extrusion_multiplier",
       per_extruder(number(&print_model::Material::extrusion_multiplier), ","));
  line("filament_type",
       per_extruder([](const print_model::Material& m) { return m.filament_type; }, ";"));
  line("filament_settings_id",
       per_extruder([&](const print_model::Material& m) { return quoted(m.name); }, ";"));
  line("filament_notes",
       per_extruder(
           [&](const print_model::Material& m) {
             return quoted(m.print_note.empty() ? m.print_summary() : m.print_note);
           },
           ";"));
  for (auto [key, field] : {std::pair{"temperature", &print_model::Material::nozzle_temperature_c},
                            std::pair{"first_layer_temperature",
                                      &print_model::Material::first_layer_nozzle_temperature_c},
                            std::pair{"bed_temperature", &print_model::Material::bed_temperature_c},
                            std::pair{"first_layer_bed_temperature",
                                      &print_model::Material::first_layer_bed_temperature_c},
                            std::pair{"filament_max_volumetric_speed",
                                      &print_model::Material::max_volumetric_speed_mm3_s}})
    if (all_stated(field)) line(key, per_extruder(number(field), ","));
  // Two extruders would otherwise get a wipe tower between the parts.
  line("wipe_tower", "0");
  return out;
}

Result<std::string> prusa_project_bytes(const Plate& plate) {
  Result<std::string> model = prusa_model_xml(plate);
  if (!model) return model.error();
  Result<std::string> config = prusa_config_xml(plate);
  if (!config) return config.error();
  std::vector<threemf::ZipEntry> entries{{"Metadata/Slic3r_PE_model.config", std::move(*config)}};
  if (std::optional<std::string> project = prusa_project_config(plate))
    entries.push_back({"Metadata/Slic3r_PE.config", std::move(*project)});
  return threemf::package_bytes(std::move(*model), std::move(entries));
}

}  // namespace rolypoly::slicer
