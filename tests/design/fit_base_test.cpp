#include "design/fit_base.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "design/base_shape.h"

namespace rolypoly::design {
namespace {

constexpr double kPla = 1.24;  // g/cm³

// Eq. 23 written out again in (a, r), independently of the optimiser's (r, 2ar) form.
struct Reference {
  UpperPart upper;
  BaseWeights weights;
  BaseLimits limits;
  double density_g_mm3 = kPla * 1e-3;

  double cm(double a, double r) const {
    const double m_l = 0.5 * density_g_mm3 * std::numbers::pi * a * (r * r) * (r * r);  // eq. 11
    const double c_u = upper.centroid_above_interface_mm + a * r * r;                   // eq. 10
    const double c_l = 2.0 / 3.0 * a * r * r;                                           // eq. 12
    return (c_u * upper.mass_g + c_l * m_l) / (upper.mass_g + m_l);                     // eq. 13
  }
  double objective(double a, double r) const {
    const double m_l = 0.5 * density_g_mm3 * std::numbers::pi * a * (r * r) * (r * r);
    const double ru = upper.footprint_radius_mm;
    return m_l / upper.mass_g + weights.shape * (ru - r) * (ru - r) / (ru * ru) +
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
  // Best of an n × n grid over r and the base height h = a r², feasible samples only.
  double sampled_minimum(int n) const {
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      const double r =
          limits.min_radius_mm + (limits.max_radius_mm - limits.min_radius_mm) * i / (n - 1.0);
      // The margin alone allows h ≤ r√(3·margin)/2 (c_M ≥ c_L).
      const double h_cap =
          std::min(limits.max_total_height_mm, r * std::sqrt(3.0 * limits.margin) / 2.0);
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
  return {
      // The paper's candle (Fig. 9): 24.66 g, r_u = 12.5 mm.
      {"candle", {{24.66, 30.0, 12.5, 95.0}, {}, bed}},
      {"small light", {{3.0, 10.0, 8.0, 30.0}, {}, bed}},
      {"large heavy", {{400.0, 60.0, 40.0, 150.0}, {}, bed}},
      {"narrow tall", {{50.0, 50.0, 6.0, 120.0}, {}, bed}},
      {"wide low", {{50.0, 8.0, 45.0, 30.0}, {}, bed}},
      // Margin inactive: a weak amplitude weight leaves the base at its minimum height.
      {"margin inactive", {{25.0, 20.0, 20.0, 60.0}, {0.2, 0.2, 0.2}, bed}},
      {"no amplitude term", {{24.66, 30.0, 12.5, 95.0}, {0.2, 0.2, 0.0}, bed}},
      {"strong shape term", {{24.66, 30.0, 12.5, 95.0}, {2.0, 0.2, 6.0}, bed}},
      {"bed limit active",
       {{400.0, 60.0, 40.0, 150.0}, {}, {.max_radius_mm = 40.0, .max_total_height_mm = 250.0}}},
      {"height limit active",
       {{400.0, 60.0, 40.0, 150.0}, {}, {.max_radius_mm = 110.0, .max_total_height_mm = 8.0}}},
      {"margin at threshold",
       {{24.66, 30.0, 12.5, 95.0},
        {},
        {.max_radius_mm = 100.0, .max_total_height_mm = 200.0, .margin = 1.0}}},
  };
}

TEST(FitBase, NoDenseSampleBeatsTheCertifiedOptimum) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const Reference& ref = c.ref;
    const Result<BaseFit> fit = fit_base(ref.upper, kPla, ref.weights, ref.limits);
    ASSERT_TRUE(fit.ok()) << fit.error().message;
    const double a = fit->shape.a_per_mm, r = fit->shape.radius_mm;
    EXPECT_TRUE(ref.feasible(a, r, 1e-12));
    EXPECT_NEAR(fit->objective, ref.objective(a, r), 1e-12);
    EXPECT_LE(fit->certified_gap, 1e-9);
    EXPECT_LT(fit->evaluations, 20000u);
    const double sampled = ref.sampled_minimum(2000);
    // Never beaten (beyond the certificate), and the samples do come close to it.
    EXPECT_GE(sampled, fit->objective - fit->certified_gap - 1e-12);
    EXPECT_LE(sampled, fit->objective + 5e-3);
  }
}

// The largest a with 2a·c_M ≤ margin at radius r (2a·c_M grows with a), by bisection.
double margin_a(const Reference& ref, double r) {
  double lo = 0.0, hi = 10.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (2.0 * mid * ref.cm(mid, r) <= ref.limits.margin ? lo : hi) = mid;
  }
  return lo;
}

TEST(FitBase, TheAnswerIsLocatedPreciselyAndMovesSmoothlyWithTheInput) {
  const Reference ref{
      {24.66, 30.0, 12.5, 95.0}, {}, {.max_radius_mm = 100.0, .max_total_height_mm = 200.0}};
  const Result<BaseFit> fit = fit_base(ref.upper, kPla, ref.weights, ref.limits);
  ASSERT_TRUE(fit.ok());
  const double r = fit->shape.radius_mm;
  // Neighbours along the active margin curve are no better: a stationary point, not just
  // a box centre within the certified value.
  for (double step : {-1e-3, -1e-5, 1e-5, 1e-3}) {
    const double r2 = r * (1.0 + step);
    EXPECT_GE(ref.objective(margin_a(ref, r2), r2), fit->objective - 1e-13) << step;
  }
  // Deterministic, and a tiny change of U moves the base a tiny amount (Phase 1 / Phase 2
  // alternation relies on both).
  const Result<BaseFit> again = fit_base(ref.upper, kPla, ref.weights, ref.limits);
  EXPECT_EQ(again->shape.radius_mm, r);
  EXPECT_EQ(again->shape.a_per_mm, fit->shape.a_per_mm);
  // Linearly, not in steps of the last box's width.
  auto radius_change = [&](double relative) {
    UpperPart nudged = ref.upper;
    nudged.mass_g *= 1.0 + relative;
    return fit_base(nudged, kPla, ref.weights, ref.limits)->shape.radius_mm - r;
  };
  const double once = radius_change(1e-6), twice = radius_change(2e-6);
  EXPECT_GT(std::abs(once), 1e-9);
  EXPECT_LT(std::abs(once), 1e-4);
  EXPECT_NEAR(twice, 2.0 * once, 0.02 * std::abs(twice));
}

TEST(FitBase, ReportsTheTermsOfEquation23AtItsAnswer) {
  const Reference ref{
      {24.66, 30.0, 12.5, 95.0}, {}, {.max_radius_mm = 100.0, .max_total_height_mm = 200.0}};
  const Result<BaseFit> fit = fit_base(ref.upper, kPla, ref.weights, ref.limits);
  ASSERT_TRUE(fit.ok());
  const double a = fit->shape.a_per_mm, r = fit->shape.radius_mm;
  EXPECT_NEAR(fit->cm_height_mm, ref.cm(a, r), 1e-12);
  EXPECT_NEAR(fit->margin_ratio, 2.0 * a * fit->cm_height_mm, 1e-12);
  EXPECT_NEAR(fit->mass_ratio, base_mass_g(fit->shape, kPla) / ref.upper.mass_g, 1e-12);
  EXPECT_NEAR(fit->amplitude_term, std::atan(1.0 / (2.0 * a * r)), 1e-12);
  EXPECT_NEAR(fit->objective,
              fit->mass_ratio + 0.2 * fit->shape_term + 0.2 * fit->stability_term +
                  6.0 * fit->amplitude_term,
              1e-12);
  // With λ_D = 6 the amplitude pushes the base to the stability margin.
  EXPECT_NEAR(fit->margin_ratio, 0.9, 1e-9);
  EXPECT_EQ(classify_balance(fit->shape, fit->cm_height_mm), Balance::kRightsItself);
}

// Paper Table 3: as λ_S grows, r approaches U's footprint radius and the amplitude drops.
TEST(FitBase, LargerShapeWeightFitsTheFootprintAndSwingsLess) {
  const UpperPart goblet{24.66, 30.0, 12.5, 95.0};
  const BaseLimits bed{.max_radius_mm = 100.0, .max_total_height_mm = 200.0};
  double last_distance = std::numeric_limits<double>::infinity();
  double last_amplitude = 90.0;
  for (double shape_weight : {0.0, 0.2, 0.5, 1.0, 2.0}) {
    SCOPED_TRACE(shape_weight);
    const Result<BaseFit> fit = fit_base(goblet, kPla, {shape_weight, 0.2, 6.0}, bed);
    ASSERT_TRUE(fit.ok());
    const double distance = std::abs(fit->shape.radius_mm - goblet.footprint_radius_mm);
    const double amplitude = swing_amplitude_deg(fit->shape);
    EXPECT_LT(distance, last_distance);
    EXPECT_LT(amplitude, last_amplitude);
    last_distance = distance;
    last_amplitude = amplitude;
  }
}

// Paper Fig. 9: without D (λ_D = 0) the base comes out much flatter and barely swings.
TEST(FitBase, WithoutTheAmplitudeTermTheBaseIsFlatterAndSwingsLess) {
  const UpperPart candle{24.66, 30.0, 12.5, 95.0};
  const BaseLimits bed{.max_radius_mm = 100.0, .max_total_height_mm = 200.0};
  const Result<BaseFit> with_d = fit_base(candle, kPla, {}, bed);
  const Result<BaseFit> without_d = fit_base(candle, kPla, {0.2, 0.2, 0.0}, bed);
  ASSERT_TRUE(with_d.ok() && without_d.ok());
  EXPECT_LT(without_d->shape.a_per_mm, 0.6 * with_d->shape.a_per_mm);
  EXPECT_LT(swing_amplitude_deg(without_d->shape), 0.5 * swing_amplitude_deg(with_d->shape));
  EXPECT_LT(without_d->margin_ratio, with_d->margin_ratio);  // and it is more stable
  // The flat optimum is held up by the printable minimum height.
  EXPECT_NEAR(without_d->shape.height_mm(), bed.min_height_mm, 1e-9);
}

TEST(FitBase, TooSmallABedForATallHeavyUpperPartIsInfeasible) {
  const UpperPart tall{500.0, 120.0, 10.0, 240.0};
  const Result<BaseFit> fit =
      fit_base(tall, kPla, {}, {.max_radius_mm = 10.0, .max_total_height_mm = 200.0});
  ASSERT_FALSE(fit.ok());
  EXPECT_EQ(fit.error().code, ErrorCode::kInfeasible);
  EXPECT_NE(fit.error().message.find("wider base"), std::string::npos) << fit.error().message;
  // The same part on a big bed is fine: a wide, heavy base holds it.
  EXPECT_TRUE(
      fit_base(tall, kPla, {}, {.max_radius_mm = 150.0, .max_total_height_mm = 200.0}).ok());
}

TEST(FitBase, ContradictoryLimitsAreInfeasibleAndBadInputIsRefused) {
  const UpperPart u{24.66, 30.0, 12.5, 95.0};
  EXPECT_EQ(
      fit_base(u, kPla, {}, {.max_radius_mm = 4.0, .max_total_height_mm = 200.0}).error().code,
      ErrorCode::kInfeasible);
  EXPECT_EQ(
      fit_base(u, kPla, {}, {.max_radius_mm = 100.0, .max_total_height_mm = 1.0}).error().code,
      ErrorCode::kInfeasible);
  EXPECT_EQ(
      fit_base(u, 0.0, {}, {.max_radius_mm = 100.0, .max_total_height_mm = 200.0}).error().code,
      ErrorCode::kInvalidArgument);
  EXPECT_EQ(fit_base({0.0, 30.0, 12.5, 95.0}, kPla, {},
                     {.max_radius_mm = 100.0, .max_total_height_mm = 200.0})
                .error()
                .code,
            ErrorCode::kInvalidArgument);
  EXPECT_EQ(
      fit_base(u, kPla, {-1.0, 0.2, 6.0}, {.max_radius_mm = 100.0, .max_total_height_mm = 200.0})
          .error()
          .code,
      ErrorCode::kInvalidArgument);
  EXPECT_EQ(
      fit_base(u, kPla, {}, {.max_radius_mm = 100.0, .max_total_height_mm = 200.0, .margin = 1.5})
          .error()
          .code,
      ErrorCode::kInvalidArgument);
  EXPECT_EQ(
      fit_base(u, kPla, {}, {.max_radius_mm = NAN, .max_total_height_mm = 200.0}).error().code,
      ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace rolypoly::design
