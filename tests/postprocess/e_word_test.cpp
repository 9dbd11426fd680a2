#include "postprocess/e_word.h"

#include <gtest/gtest.h>

namespace rolypoly::postprocess {
namespace {

std::string replaced(std::string_view line, double value) {
  auto span = find_e_value(line);
  EXPECT_TRUE(span) << line;
  return span ? with_e_value(line, *span, value) : std::string(line);
}

TEST(EWord, ReplacesOnlyTheNumberAndKeepsTheRestOfTheLine) {
  EXPECT_EQ(replaced("G1 X77.722 Y110.658 E2.01210", 2.5), "G1 X77.722 Y110.658 E2.50000");
  EXPECT_EQ(replaced("G1 X1 E.5 F1800 ; infill E9", 0.25), "G1 X1 E0.25000 F1800 ; infill E9");
  EXPECT_EQ(replaced("G1X1E2Y3", 4.0), "G1X1E4.00000Y3");
  EXPECT_EQ(replaced("g1 x1 e-0.8", -0.4), "g1 x1 e-0.40000");
  // More decimals than five are kept.
  EXPECT_EQ(replaced("G1 X1 E0.0123456", 0.0246912), "G1 X1 E0.0246912");
  // No negative zero.
  EXPECT_EQ(replaced("G1 X1 E0.1", -0.000000001), "G1 X1 E0.00000");
}

TEST(EWord, IgnoresCommentsQuotesAndWordsThatAreNotParameters) {
  EXPECT_FALSE(find_e_value("G1 X1 Y2 ; E5"));
  EXPECT_FALSE(find_e_value("G1 X1 (E5) Y2"));
  EXPECT_FALSE(find_e_value("M862.3 P \"MK3SE\""));
  EXPECT_FALSE(find_e_value("G1 X1 E"));
  EXPECT_FALSE(find_e_value("G1 X1 E-"));
  auto span = find_e_value("G1 (E1) X1 E3.25 ; E4");
  ASSERT_TRUE(span);
  EXPECT_EQ(span->begin, 12u);
  EXPECT_EQ(span->end, 16u);
  EXPECT_EQ(span->decimals, 2);
}

}  // namespace
}  // namespace rolypoly::postprocess
