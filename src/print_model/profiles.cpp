#include "print_model/profiles.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

namespace rolypoly::print_model {
namespace {

using nlohmann::json;

constexpr std::uintmax_t kMaxProfileBytes = 1 << 20;

Result<json> parse_json(std::string_view text, std::string_view name, std::string_view kind) {
  json doc = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded() || !doc.is_object())
    return make_error(ErrorCode::kParse, "not a JSON object; fix the file's syntax",
                      std::string(name));
  if (doc.contains("kind") && doc["kind"] != kind)
    return make_error(ErrorCode::kParse,
                      fmt::format("\"kind\" is {}, expected \"{}\"", doc["kind"].dump(), kind),
                      std::string(name));
  return doc;
}

// Reads a required positive number field.
Result<double> positive(const json& doc, const char* key, std::string_view name) {
  auto it = doc.find(key);
  if (it == doc.end() || !it->is_number())
    return make_error(ErrorCode::kParse, fmt::format("missing number \"{}\"", key),
                      std::string(name));
  const double v = it->get<double>();
  if (!std::isfinite(v) || v <= 0)
    return make_error(ErrorCode::kParse, fmt::format("\"{}\" must be positive, is {}", key, v),
                      std::string(name));
  return v;
}

Result<int> count(const json& doc, const char* key, std::string_view name, int max) {
  auto it = doc.find(key);
  if (it == doc.end() || !it->is_number_integer())
    return make_error(ErrorCode::kParse, fmt::format("missing whole number \"{}\"", key),
                      std::string(name));
  const std::int64_t v = it->get<std::int64_t>();
  if (v < 0 || v > max)
    return make_error(ErrorCode::kParse,
                      fmt::format("\"{}\" must be between 0 and {}, is {}", key, max, v),
                      std::string(name));
  return static_cast<int>(v);
}

std::string text_field(const json& doc, const char* key, std::string fallback) {
  auto it = doc.find(key);
  return it != doc.end() && it->is_string() ? it->get<std::string>() : fallback;
}

Result<std::string> read_small_file(const std::filesystem::path& file) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(file, ec);
  if (ec) return make_error(ErrorCode::kIo, "cannot read profile: " + ec.message(), file.string());
  if (size > kMaxProfileBytes)
    return make_error(ErrorCode::kLimit, "profile larger than 1 MiB", file.string());
  std::ifstream in(file, std::ios::binary);
  if (!in) return make_error(ErrorCode::kIo, "cannot open profile", file.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

template <class T, class Parse>
Result<T> load(const std::filesystem::path& file, Parse parse) {
  Result<std::string> text = read_small_file(file);
  if (!text) return text.error();
  Result<T> parsed = parse(*text, file.string());
  if (parsed) parsed->id = file.stem().string();
  return parsed;
}

}  // namespace

double DensityProfile::fraction_for_nominal(double nominal) const {
  assert(points.size() >= 2);
  if (nominal <= points.front().first) return points.front().second;
  for (std::size_t i = 1; i < points.size(); ++i) {
    if (nominal <= points[i].first) {
      const auto [x0, y0] = points[i - 1];
      const auto [x1, y1] = points[i];
      return y0 + (y1 - y0) * (nominal - x0) / (x1 - x0);
    }
  }
  return points.back().second;
}

double DensityProfile::nominal_for_fraction(double fraction) const {
  assert(points.size() >= 2);
  if (fraction <= points.front().second) return points.front().first;
  for (std::size_t i = 1; i < points.size(); ++i) {
    if (fraction <= points[i].second) {
      const auto [x0, y0] = points[i - 1];
      const auto [x1, y1] = points[i];
      return y1 == y0 ? x1 : x0 + (x1 - x0) * (fraction - y0) / (y1 - y0);
    }
  }
  return points.back().first;
}

Result<Material> parse_material(std::string_view text, std::string_view name) {
  Result<json> doc = parse_json(text, name, "material");
  if (!doc) return doc.error();
  Result<double> density = positive(*doc, "density_g_cm3", name);
  if (!density) return density.error();
  if (*density > 25.0)
    return make_error(ErrorCode::kParse, "density_g_cm3 above 25 g/cm³ is not a printable material",
                      std::string(name));
  Material m;
  m.name = text_field(*doc, "name", std::string(name));
  m.density_g_cm3 = *density;
  // Print settings are optional; a value outside what any FDM printer does is a typo.
  // 0 is "not stated" for all but the flow.
  struct Bounded {
    const char* key;
    double* field;
    double lo, hi;
    bool zero_unstated;
  };
  for (const Bounded& b :
       {Bounded{"extrusion_multiplier", &m.extrusion_multiplier, 0.2, 2.0, false},
        Bounded{"nozzle_temperature_c", &m.nozzle_temperature_c, 150, 450, true},
        Bounded{"first_layer_nozzle_temperature_c", &m.first_layer_nozzle_temperature_c, 150, 450,
                true},
        Bounded{"bed_temperature_c", &m.bed_temperature_c, 0, 150, true},
        Bounded{"first_layer_bed_temperature_c", &m.first_layer_bed_temperature_c, 0, 150, true},
        Bounded{"max_volumetric_speed_mm3_s", &m.max_volumetric_speed_mm3_s, 0.1, 100, true},
        Bounded{"min_nozzle_mm", &m.min_nozzle_mm, 0.1, 2.0, true},
        Bounded{"density_holds_at_nozzle_c", &m.density_holds_at_nozzle_c, 150, 450, true}}) {
    auto it = doc->find(b.key);
    if (it == doc->end() || it->is_null()) continue;
    const double v = it->is_number() ? it->get<double>() : NAN;
    if (b.zero_unstated && v == 0) continue;
    if (!(v >= b.lo && v <= b.hi))
      return make_error(ErrorCode::kParse,
                        fmt::format("\"{}\" must be a number from {} to {}", b.key, b.lo, b.hi),
                        std::string(name));
    *b.field = v;
  }
  if (m.first_layer_nozzle_temperature_c == 0)
    m.first_layer_nozzle_temperature_c = m.nozzle_temperature_c;
  if (m.first_layer_bed_temperature_c == 0) m.first_layer_bed_temperature_c = m.bed_temperature_c;
  if (m.printed_density_g_cm3() > 25.0)
    return make_error(ErrorCode::kParse,
                      "density_g_cm3 × extrusion_multiplier above 25 g/cm³ is not a printable "
                      "material",
                      std::string(name));
  for (auto [key, field] :
       {std::pair{"abrasive", &m.abrasive}, std::pair{"base_candidate", &m.base_candidate}}) {
    auto it = doc->find(key);
    if (it == doc->end()) continue;
    if (!it->is_boolean())
      return make_error(ErrorCode::kParse, fmt::format("\"{}\" must be true or false", key),
                        std::string(name));
    *field = it->get<bool>();
  }
  m.filament_type = text_field(*doc, "filament_type", m.filament_type);
  m.density_source = text_field(*doc, "density_source", "");
  m.print_note = text_field(*doc, "print_note", "");
  return m;
}

std::string Material::print_summary() const {
  std::string s;
  if (nozzle_temperature_c > 0)
    s += first_layer_nozzle_temperature_c != nozzle_temperature_c
             ? fmt::format("nozzle {:.0f} °C (first layer {:.0f} °C)", nozzle_temperature_c,
                           first_layer_nozzle_temperature_c)
             : fmt::format("nozzle {:.0f} °C", nozzle_temperature_c);
  if (bed_temperature_c > 0)
    s += fmt::format("{}bed {:.0f} °C", s.empty() ? "" : ", ", bed_temperature_c);
  if (extrusion_multiplier != 1.0)
    s += fmt::format("{}flow {:.0f} %", s.empty() ? "" : ", ", 100 * extrusion_multiplier);
  if (abrasive)
    s += fmt::format("{}abrasive: a hardened-steel nozzle{}", s.empty() ? "" : ", ",
                     min_nozzle_mm > 0 ? fmt::format(" of at least {:.1f} mm", min_nozzle_mm) : "");
  else if (min_nozzle_mm > 0)
    s += fmt::format("{}nozzle at least {:.1f} mm", s.empty() ? "" : ", ", min_nozzle_mm);
  if (density_holds_at_nozzle_c > 0)
    s += fmt::format("{}its density holds at {:.0f} °C", s.empty() ? "" : ", ",
                     density_holds_at_nozzle_c);
  return s;
}

Result<PrinterProfile> parse_printer(std::string_view text, std::string_view name) {
  Result<json> doc = parse_json(text, name, "printer");
  if (!doc) return doc.error();
  PrinterProfile p;
  p.name = text_field(*doc, "name", std::string(name));
  for (auto [key, field] :
       {std::pair{"bed_x_mm", &p.bed_x_mm}, std::pair{"bed_y_mm", &p.bed_y_mm},
        std::pair{"max_height_mm", &p.max_height_mm}, std::pair{"nozzle_mm", &p.nozzle_mm}}) {
    Result<double> v = positive(*doc, key, name);
    if (!v) return v.error();
    *field = *v;
  }
  p.pause_gcode = text_field(*doc, "pause_gcode", p.pause_gcode);
  if (!is_known_pause_gcode(p.pause_gcode))
    return make_error(ErrorCode::kParse,
                      "\"pause_gcode\" must be one of M601, M600, M0, M1, M25, M226, not \"" +
                          p.pause_gcode + "\"",
                      std::string(name));
  return p;
}

bool is_known_pause_gcode(std::string_view c) {
  return c == "M601" || c == "M600" || c == "M0" || c == "M1" || c == "M25" || c == "M226";
}

Result<PrintProfile> parse_print(std::string_view text, std::string_view name) {
  Result<json> doc = parse_json(text, name, "print");
  if (!doc) return doc.error();
  PrintProfile p;
  p.name = text_field(*doc, "name", std::string(name));
  for (auto [key, field] :
       {std::pair{"nozzle_mm", &p.nozzle_mm}, std::pair{"line_width_mm", &p.line_width_mm},
        std::pair{"layer_height_mm", &p.layer_height_mm}}) {
    Result<double> v = positive(*doc, key, name);
    if (!v) return v.error();
    *field = *v;
  }
  for (auto [key, field] :
       {std::pair{"perimeters", &p.perimeters}, std::pair{"top_layers", &p.top_layers},
        std::pair{"bottom_layers", &p.bottom_layers}}) {
    Result<int> v = count(*doc, key, name, 100);
    if (!v) return v.error();
    *field = *v;
  }
  if (doc->contains("first_layer_height_mm")) {
    Result<double> v = positive(*doc, "first_layer_height_mm", name);
    if (!v) return v.error();
    p.first_layer_height_mm = *v;
  }
  p.infill_pattern = text_field(*doc, "infill_pattern", p.infill_pattern);
  return p;
}

Result<DensityProfile> parse_density(std::string_view text, std::string_view name) {
  Result<json> doc = parse_json(text, name, "density");
  if (!doc) return doc.error();
  DensityProfile d;
  d.name = text_field(*doc, "name", std::string(name));
  d.slicer = text_field(*doc, "slicer", "any");
  d.pattern = text_field(*doc, "pattern", "any");
  auto m = doc->find("measured");
  d.measured = m != doc->end() && m->is_boolean() && m->get<bool>();
  auto pts = doc->find("points");
  if (pts == doc->end() || !pts->is_array() || pts->size() < 2 || pts->size() > 1000)
    return make_error(ErrorCode::kParse,
                      "\"points\" must list 2 to 1000 [nominal %, fraction] pairs",
                      std::string(name));
  for (std::size_t i = 0; i < pts->size(); ++i) {
    const json& p = (*pts)[i];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
      return make_error(ErrorCode::kParse, fmt::format("point {} is not [nominal %, fraction]", i),
                        std::string(name));
    const double x = p[0].get<double>(), y = p[1].get<double>();
    if (!(x >= 0 && x <= 100 && y >= 0 && y <= 1))
      return make_error(ErrorCode::kParse,
                        fmt::format("point {}: nominal must be 0..100 % and fraction 0..1", i),
                        std::string(name));
    if (!d.points.empty() && (x <= d.points.back().first || y < d.points.back().second))
      return make_error(
          ErrorCode::kParse,
          fmt::format("point {}: points must increase in nominal % and not decrease in fraction",
                      i),
          std::string(name));
    d.points.emplace_back(x, y);
  }
  if (auto a = doc->find("anchor"); a != doc->end()) {
    auto number = [&](const char* key) -> double {
      auto v = a->is_object() ? a->find(key) : a->end();
      return v != a->end() && v->is_number() ? v->get<double>() : -1.0;
    };
    d.anchor_mm = number("mm");
    d.cube_edge_per_mm2 = number("cube_edge_per_mm2");
    if (!(d.anchor_mm >= 0 && d.anchor_mm <= 1 && d.cube_edge_per_mm2 >= 0 &&
          d.cube_edge_per_mm2 <= 10))
      return make_error(ErrorCode::kParse,
                        "\"anchor\" must be {\"mm\": 0..1, \"cube_edge_per_mm2\": 0..10}",
                        std::string(name));
  }
  return d;
}

Result<Material> load_material(const std::filesystem::path& f) {
  return load<Material>(f, parse_material);
}
Result<PrinterProfile> load_printer(const std::filesystem::path& f) {
  return load<PrinterProfile>(f, parse_printer);
}
Result<PrintProfile> load_print(const std::filesystem::path& f) {
  return load<PrintProfile>(f, parse_print);
}
Result<DensityProfile> load_density(const std::filesystem::path& f) {
  return load<DensityProfile>(f, parse_density);
}

Result<std::filesystem::path> find_profile(const std::filesystem::path& dir,
                                           std::string_view kind_folder, std::string_view id) {
  std::error_code ec;
  const std::filesystem::path direct(id);
  if (direct.has_extension() && std::filesystem::is_regular_file(direct, ec)) return direct;
  const std::filesystem::path file = dir / kind_folder / (std::string(id) + ".json");
  if (std::filesystem::is_regular_file(file, ec)) return file;
  std::string known;
  for (const std::string& s : list_profiles(dir, kind_folder))
    known += (known.empty() ? "" : ", ") + s;
  return make_error(ErrorCode::kInvalidArgument,
                    fmt::format("no {} profile \"{}\" (known: {}); give an id or a .json file",
                                kind_folder, id, known.empty() ? "none" : known),
                    (dir / kind_folder).string());
}

namespace {

// The "kind" a profile folder's profiles have: printers/ also holds the firmware and USB
// tables, which are not printer profiles.
std::string_view folder_kind(std::string_view folder) {
  if (folder == "materials") return "material";
  if (folder == "printers") return "printer";
  return folder;
}

bool is_profile_of_kind(const std::filesystem::path& file, std::string_view kind) {
  std::ifstream in(file, std::ios::binary);
  std::string text(1 << 20, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  const json doc = json::parse(text, nullptr, false);
  return doc.is_object() && doc.contains("kind") && doc["kind"].is_string() &&
         doc["kind"].get<std::string>() == kind;
}

}  // namespace

std::vector<std::string> list_profiles(const std::filesystem::path& dir,
                                       std::string_view kind_folder) {
  std::vector<std::string> ids;
  std::error_code ec;
  const std::string_view kind = folder_kind(kind_folder);
  for (const auto& entry : std::filesystem::directory_iterator(dir / kind_folder, ec))
    if (entry.path().extension() == ".json" && is_profile_of_kind(entry.path(), kind))
      ids.push_back(entry.path().stem().string());
  std::sort(ids.begin(), ids.end());
  return ids;
}

}  // namespace rolypoly::print_model
