#include "core/text.h"

#include <gtest/gtest.h>

#include <clocale>

namespace rolypoly {
namespace {

TEST(Text, AsciiLowerChangesOnlyAsciiCapitals) {
  EXPECT_EQ(ascii_lower("Spot.STL"), "spot.stl");
  EXPECT_EQ(ascii_lower("3D/3dModel.Model"), "3d/3dmodel.model");
  // Bytes of UTF-8 names stay as they are: "Ä" is 0xC3 0x84.
  EXPECT_EQ(ascii_lower("\xC3\x84.OBJ"), "\xC3\x84.obj");
  EXPECT_EQ(ascii_lower(""), "");
}

TEST(Text, TheLocaleDoesNotChangeHowANameReads) {
  // Under a Turkish locale std::tolower('I') is not 'i'; file names must not care.
  const char* previous = std::setlocale(LC_CTYPE, nullptr);
  const std::string saved = previous ? previous : "C";
  std::setlocale(LC_CTYPE, "tr_TR.UTF-8");
  EXPECT_EQ(ascii_lower("MODEL.3MF"), "model.3mf");
  EXPECT_TRUE(equals_ignoring_case("3D/3DMODEL.MODEL", "3D/3dmodel.model"));
  std::setlocale(LC_CTYPE, saved.c_str());
}

TEST(Text, EqualsIgnoringCaseComparesWholeNames) {
  EXPECT_TRUE(equals_ignoring_case("3D/3dmodel.model", "3d/3DMODEL.MODEL"));
  EXPECT_FALSE(equals_ignoring_case("3D/3dmodel.model", "3D/3dmodel.model "));
  EXPECT_FALSE(equals_ignoring_case("a", "b"));
  EXPECT_TRUE(equals_ignoring_case("", ""));
}

}  // namespace
}  // namespace rolypoly
