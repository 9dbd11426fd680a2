// The printer profile's pause command for a weight pocket (README "A weight in the base").
#include <gtest/gtest.h>

#include <filesystem>

#include "print_model/profiles.h"

namespace rolypoly::print_model {
namespace {

const std::filesystem::path kProfiles = std::filesystem::path(ROLYPOLY_SOURCE_DIR) / "profiles";

TEST(PauseGcode, ShippedPrintersPauseAsTheirFirmwareCan) {
  // Prusa firmware and Buddy: M601; Creality's stock Ender-3 Marlin has no M600
  // (ADVANCED_PAUSE_FEATURE off) but an LCD, so M0 waits for a click.
  for (auto [id, pause] : {std::pair{"prusa_mk3s", "M601"}, std::pair{"prusa_mini", "M601"},
                           std::pair{"creality_ender3", "M0"}}) {
    Result<PrinterProfile> p = load_printer(kProfiles / "printers" / (std::string(id) + ".json"));
    ASSERT_TRUE(p) << id;
    EXPECT_EQ(p->pause_gcode, pause) << id;
  }
}

TEST(PauseGcode, DefaultsToM601AndRefusesAnUnknownCommand) {
  const char* base =
      R"({"kind": "printer", "bed_x_mm": 200, "bed_y_mm": 200, "max_height_mm": 200, "nozzle_mm": 0.4)";
  Result<PrinterProfile> plain = parse_printer(std::string(base) + "}", "p.json");
  ASSERT_TRUE(plain);
  EXPECT_EQ(plain->pause_gcode, "M601");
  Result<PrinterProfile> m600 =
      parse_printer(std::string(base) + R"(, "pause_gcode": "M600"})", "p.json");
  ASSERT_TRUE(m600);
  EXPECT_EQ(m600->pause_gcode, "M600");
  Result<PrinterProfile> bad =
      parse_printer(std::string(base) + R"(, "pause_gcode": "G28"})", "p.json");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::kParse);
  EXPECT_NE(bad.error().message.find("pause_gcode"), std::string::npos);
  EXPECT_EQ(bad.error().where, "p.json");
}

}  // namespace
}  // namespace rolypoly::print_model
