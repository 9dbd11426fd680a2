#include "design/base_shape.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace rolypoly::design {
namespace {

constexpr double kPlaDensity = 1.24;  // g/cm³

// L alone: its centre of mass is its own centroid.
Balance classify_alone(const BaseShape& base) {
  return classify_balance(base, base_centroid_height_mm(base));
}

TEST(BaseShape, MassAndCentroidAreThePaperClosedForms) {
  const BaseShape base{0.03, 20.0};
  EXPECT_NEAR(base.height_mm(), 12.0, 1e-12);
  // ½ ρ π a r⁴ with ρ = 1.24e-3 g/mm³ (eq. 11); ⅔ a r² (eq. 12).
  EXPECT_NEAR(base_mass_g(base, kPlaDensity), 0.5 * 1.24e-3 * std::numbers::pi * 0.03 * 160000.0,
              1e-12);
  EXPECT_NEAR(base_centroid_height_mm(base), 8.0, 1e-12);
  EXPECT_NEAR(righting_height_mm(base), 1.0 / 0.06, 1e-12);
}

TEST(BaseShape, BaseAloneRightsItselfExactlyWhileArIsAtMostHalfRootThree) {
  // Eq. 15: 2a·(⅔ a r²) ≤ 1  ⇔  a r ≤ √3/2.
  const double limit_ar = std::sqrt(3.0) / 2.0;
  const BaseShape at_limit{limit_ar / 25.0, 25.0};
  EXPECT_NEAR(2.0 * at_limit.a_per_mm * base_centroid_height_mm(at_limit), 1.0, 1e-12);
  EXPECT_EQ(classify_balance(at_limit, base_centroid_height_mm(at_limit), 0.0), Balance::kLimit);
  EXPECT_EQ(classify_alone(BaseShape{0.99 * limit_ar / 25.0, 25.0}), Balance::kRightsItself);
  EXPECT_EQ(classify_alone(BaseShape{1.01 * limit_ar / 25.0, 25.0}), Balance::kFalls);
}

// Paper Table 1 (L alone, PLA). The table prints a = 0.0346 and r = 28.86, which are √3/50 and
// √3/0.06 rounded to its digits: the classification is tested at the printed values (they lie
// within the 0.5 % limit band), the 60.00° amplitudes at the exact limit values (the printed
// ones give 59.97° and 59.99°; the table's a·r = 0.8660 is also the exact √3/2). Models that fall
// have no amplitude ("—", the paper prints 0°).
TEST(BaseShape, PaperTable1SameRadiusDifferentA) {
  const BaseShape m1{0.0292, 25.0}, m2{0.0346, 25.0}, m3{0.04, 25.0};
  EXPECT_EQ(classify_alone(m1), Balance::kRightsItself);
  EXPECT_EQ(classify_alone(m2), Balance::kLimit);
  EXPECT_EQ(classify_alone(m3), Balance::kFalls);
  EXPECT_NEAR(swing_amplitude_deg(m1), 55.59, 0.005);
  EXPECT_NEAR(swing_amplitude_deg(BaseShape{std::sqrt(3.0) / 50.0, 25.0}), 60.00, 0.005);
  EXPECT_NEAR(m1.a_per_mm * m1.radius_mm, 0.7300, 5e-5);
  EXPECT_NEAR(m3.a_per_mm * m3.radius_mm, 1.0000, 5e-5);
}

TEST(BaseShape, PaperTable1SameADifferentRadius) {
  const BaseShape m4{0.03, 20.0}, m5{0.03, 28.86}, m6{0.03, 36.0};
  EXPECT_EQ(classify_alone(m4), Balance::kRightsItself);
  EXPECT_EQ(classify_alone(m5), Balance::kLimit);
  EXPECT_EQ(classify_alone(m6), Balance::kFalls);
  EXPECT_NEAR(swing_amplitude_deg(m4), 50.19, 0.005);
  EXPECT_NEAR(swing_amplitude_deg(BaseShape{0.03, std::sqrt(3.0) / 0.06}), 60.00, 0.005);
  EXPECT_NEAR(m4.a_per_mm * m4.radius_mm, 0.6000, 5e-5);
  EXPECT_NEAR(m6.a_per_mm * m6.radius_mm, 1.0800, 5e-5);
}

TEST(BaseShape, LimitBandIsHalfAPercentOfTheThreshold) {
  const BaseShape base{0.05, 10.0};  // R = 10 mm
  EXPECT_EQ(classify_balance(base, 9.94), Balance::kRightsItself);
  EXPECT_EQ(classify_balance(base, 9.96), Balance::kLimit);
  EXPECT_EQ(classify_balance(base, 10.04), Balance::kLimit);
  EXPECT_EQ(classify_balance(base, 10.06), Balance::kFalls);
}

}  // namespace
}  // namespace rolypoly::design
