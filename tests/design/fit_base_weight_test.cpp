// Phase 2 with a fixed mass in the base (a weight in a pocket): the certified optimum still
// holds against dense sampling, also where a low weight breaks the monotonicity in r that the
// search uses without one (see the top of fit_base.cpp).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "design/fit_base.h"

namespace rolypoly::design {
namespace {

constexpr double kPla = 1.24;  // g/cm³

// Eq. 23 in (a, r), with the extra mass m_e at z_e in c_M.
struct Reference {
  UpperPart upper;
  BaseWeights weights;
  BaseLimits limits;
  AxisMass extra;
  double density_g_mm3 = kPla * 1e-3;

  double mass_l(double a, double r) const {
    return 0.5 * density_g_mm3 * std::numbers::pi * a * r * r * r * r;
  }
  double cm(double a, double r) const {
    const double c_u = upper.centroid_above_interface_mm + a * r * r, c_l = 2.0 / 3.0 * a * r * r;
    return (c_u * upper.mass_g + c_l * mass_l(a, r) + extra.moment_g_mm) /
           (upper.mass_g + mass_l(a, r) + extra.mass_g);
  }
  double objective(double a, double r) const {
    const double ru = upper.footprint_radius_mm;
    return mass_l(a, r) / upper.mass_g + weights.shape * (ru - r) * (ru - r) / (ru * ru) +
           weights.stability * cm(a, r) / (1.0 / (2.0 * a) + a * r * r) +
           weights.amplitude * std::atan(1.0 / (2.0 * a * r));
  }
  bool feasible(double a, double r, double slack = 0.0) const {
    const double h = a * r * r;
    return r >= limits.min_radius_mm - slack && r <= limits.max_radius_mm + slack &&
           h >= limits.min_height_mm * (1 - slack) &&
           h <= limits.max_total_height_mm * (1 + slack) &&
           2.0 * a * cm(a, r) <= limits.margin * (1 + slack);
  }
  double sampled_minimum(int n) const {
    double best = std::numeric_limits<double>::infinity();
    const double spread = std::sqrt(1.0 + extra.mass_g / upper.mass_g);
    for (int i = 0; i < n; ++i) {
      const double r =
          limits.min_radius_mm + (limits.max_radius_mm - limits.min_radius_mm) * i / (n - 1.0);
      const double h_cap =
          std::min(limits.max_total_height_mm, spread * r * std::sqrt(3.0 * limits.margin) / 2.0);
      for (int j = 0; j < n; ++j) {
        const double h = limits.min_height_mm + (h_cap - limits.min_height_mm) * j / (n - 1.0);
        const double a = h / (r * r);
        if (feasible(a, r)) best = std::min(best, objective(a, r));
      }
    }
    return best;
  }
};

struct Case {
  std::string name;
  Reference ref;
};

std::vector<Case> cases() {
  const BaseLimits bed{.max_radius_mm = 100.0, .max_total_height_mm = 200.0};
  BaseLimits tall_min = bed;
  tall_min.min_height_mm = 16.0;  // a pocket that needs a tall base
  return {
      // The candle with a 12.7 mm ball: 8.42 g of steel less 2.24 g of plastic, centre 8 mm up.
      {"candle with a ball", {{24.66, 30.0, 12.5, 95.0}, {}, bed, {6.18, 6.18 * 8.0}}},
      {"candle with a ball, tall pocket",
       {{24.66, 30.0, 12.5, 95.0}, {}, tall_min, {6.18, 6.18 * 9.0}}},
      // A light U over a heavy weight near the floor: c_M/r rises with r at fixed 2ar here.
      {"light upper, heavy low weight", {{3.0, 10.0, 8.0, 30.0}, {}, bed, {20.0, 20.0 * 1.5}}},
      {"coins under a heavy upper", {{400.0, 60.0, 40.0, 150.0}, {}, bed, {30.0, 30.0 * 6.0}}},
      {"weight at the floor", {{50.0, 8.0, 45.0, 30.0}, {}, bed, {10.0, 0.0}}},
  };
}

TEST(FitBaseWithWeight, NoDenseSampleBeatsTheCertifiedOptimum) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const Reference& ref = c.ref;
    const Result<BaseFit> fit = fit_base(ref.upper, kPla, ref.weights, ref.limits, ref.extra);
    ASSERT_TRUE(fit.ok()) << fit.error().message;
    const double a = fit->shape.a_per_mm, r = fit->shape.radius_mm;
    EXPECT_TRUE(ref.feasible(a, r, 1e-12));
    EXPECT_NEAR(fit->objective, ref.objective(a, r), 1e-12);
    EXPECT_NEAR(fit->cm_height_mm, ref.cm(a, r), 1e-9);
    EXPECT_LE(fit->certified_gap, 1e-9);
    const double sampled = ref.sampled_minimum(2000);
    EXPECT_GE(sampled, fit->objective - fit->certified_gap - 1e-12);
    EXPECT_LE(sampled, fit->objective + 5e-3);
  }
}

TEST(FitBaseWithWeight, NoExtraMassIsExactlyTheSearchWithout) {
  const UpperPart candle{24.66, 30.0, 12.5, 95.0};
  const BaseLimits bed{.max_radius_mm = 100.0, .max_total_height_mm = 200.0};
  const Result<BaseFit> plain = fit_base(candle, kPla, {}, bed);
  const Result<BaseFit> zero = fit_base(candle, kPla, {}, bed, AxisMass{});
  ASSERT_TRUE(plain && zero);
  EXPECT_EQ(plain->shape.a_per_mm, zero->shape.a_per_mm);
  EXPECT_EQ(plain->shape.radius_mm, zero->shape.radius_mm);
  EXPECT_EQ(plain->evaluations, zero->evaluations);
}

TEST(FitBaseWithWeight, ALowWeightLowersTheCentreOfMassAndAllowsAMoreCurvedBase) {
  const UpperPart candle{24.66, 30.0, 12.5, 95.0};
  const BaseLimits bed{.max_radius_mm = 100.0, .max_total_height_mm = 200.0};
  const Result<BaseFit> plain = fit_base(candle, kPla, {}, bed);
  const Result<BaseFit> weighted = fit_base(candle, kPla, {}, bed, AxisMass{6.18, 6.18 * 8.0});
  ASSERT_TRUE(plain && weighted);
  EXPECT_LT(weighted->objective, plain->objective);
  // The margin binds in both: the weight buys a larger swing amplitude (2ar) at the same 2a·c_M.
  EXPECT_GT(weighted->shape.a_per_mm * weighted->shape.radius_mm,
            plain->shape.a_per_mm * plain->shape.radius_mm);
}

TEST(FitBaseWithWeight, NegativeExtraMassIsRefused) {
  const UpperPart candle{24.66, 30.0, 12.5, 95.0};
  const BaseLimits bed{.max_radius_mm = 100.0, .max_total_height_mm = 200.0};
  const Result<BaseFit> fit = fit_base(candle, kPla, {}, bed, AxisMass{-1.0, 0.0});
  ASSERT_FALSE(fit);
  EXPECT_EQ(fit.error().code, ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace rolypoly::design
