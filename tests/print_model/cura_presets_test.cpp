// The print profiles for Cura's presets (slicer_plugin/cura/README.md, "Cura as it comes")
// against Cura 4.13's own definitions in /usr/share/cura/resources: the profile must say what
// Cura lays with that preset, or the design's shell model is not the print's.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "print_model/profiles.h"

namespace rolypoly::print_model {
namespace {

namespace fs = std::filesystem;
const fs::path kCura = "/usr/share/cura/resources";
const fs::path kProfiles = fs::path(ROLYPOLY_SOURCE_DIR) / "profiles" / "print";

// A setting's default_value anywhere in a definition's tree of settings.
std::optional<nlohmann::json> default_of(const nlohmann::json& node, const std::string& key) {
  if (!node.is_object()) return std::nullopt;
  for (const auto& [k, v] : node.items()) {
    if (k == key && v.is_object() && v.contains("default_value")) return v["default_value"];
    if (std::optional<nlohmann::json> found = default_of(v, key)) return found;
  }
  return std::nullopt;
}

// "key = value" under [values] of a quality profile.
std::optional<std::string> quality_value(const fs::path& cfg, const std::string& key) {
  std::ifstream in(cfg);
  std::string line;
  bool values = false;
  while (std::getline(in, line)) {
    if (line.starts_with("[")) values = line == "[values]";
    if (values && line.starts_with(key + " = ")) return line.substr(key.size() + 3);
  }
  return std::nullopt;
}

TEST(CuraPresets, CuraFineIsWhatCuraLaysByDefault) {
  ASSERT_TRUE(fs::exists(kCura / "definitions" / "fdmprinter.def.json"))
      << "the Debian package cura (setup.sh installs it)";
  std::ifstream in(kCura / "definitions" / "fdmprinter.def.json");
  const nlohmann::json fdm = nlohmann::json::parse(in);
  // The default quality of fdmprinter is "Fine" (quality_type normal) and sets no layer height.
  EXPECT_EQ(quality_value(kCura / "quality" / "normal.inst.cfg", "layer_height"), std::nullopt);
  const double layer = default_of(fdm, "layer_height")->get<double>();
  const double line = default_of(fdm, "line_width")->get<double>();
  const double wall = default_of(fdm, "wall_thickness")->get<double>();
  const double top_bottom = default_of(fdm, "top_bottom_thickness")->get<double>();
  const std::string pattern = default_of(fdm, "infill_pattern")->get<std::string>();

  Result<PrintProfile> fine = load_print(kProfiles / "cura_fine_0.1mm.json");
  ASSERT_TRUE(fine) << fine.error().describe();
  EXPECT_DOUBLE_EQ(fine->layer_height_mm, layer);
  EXPECT_DOUBLE_EQ(fine->line_width_mm, line);
  // wall_line_count = round((wall − line) / line) + 1; top/bottom layers = ceil(thickness / layer).
  EXPECT_EQ(fine->perimeters, static_cast<int>(std::lround((wall - line) / line)) + 1);
  EXPECT_EQ(fine->top_layers, static_cast<int>(std::ceil(top_bottom / layer - 1e-9)));
  EXPECT_EQ(fine->bottom_layers, static_cast<int>(std::ceil(top_bottom / layer - 1e-9)));
  EXPECT_EQ(fine->infill_pattern, pattern);
}

TEST(CuraPresets, CuraStandardIsTheCrealityStandardQuality) {
  const fs::path standard =
      kCura / "quality" / "creality" / "base" / "base_global_standard.inst.cfg";
  ASSERT_TRUE(fs::exists(standard));
  const double layer = std::stod(*quality_value(standard, "layer_height"));
  // top_bottom_thickness = layer_height_0 + layer_height * 3, with layer_height_0 = layer.
  const double first = std::stod(*quality_value(standard, "layer_height_0"));
  Result<PrintProfile> p = load_print(kProfiles / "cura_standard_0.2mm.json");
  ASSERT_TRUE(p) << p.error().describe();
  EXPECT_DOUBLE_EQ(p->layer_height_mm, layer);
  EXPECT_EQ(p->top_layers, static_cast<int>(std::ceil((first + 3 * layer) / layer - 1e-9)));
  EXPECT_EQ(p->bottom_layers, p->top_layers);
}

}  // namespace
}  // namespace rolypoly::print_model
