// Phase 2 with a base in its own material (docs/materials.md): the certificate holds with L's
// density in c_M, and a denser base, which only lowers c_M, never makes eq. 23 worse.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "design/fit_base.h"

namespace rolypoly::design {
namespace {

constexpr double kPla = 1.24;  // g/cm³

// Eq. 23 in (a, r), written out independently: c_M with L at its own density, the first term
// L's volume priced at U's density.
struct TwoMaterials {
  UpperPart upper;  // upper.density_g_cm3: U's
  double base_g_cm3;
  BaseLimits limits{.max_radius_mm = 100.0, .max_total_height_mm = 200.0};
  BaseWeights weights{};

  double base_mass(double a, double r) const {
    return 0.5 * base_g_cm3 * 1e-3 * std::numbers::pi * a * std::pow(r, 4);
  }
  double cm(double a, double r) const {
    const double m_l = base_mass(a, r);
    return ((upper.centroid_above_interface_mm + a * r * r) * upper.mass_g +
            2.0 / 3.0 * a * r * r * m_l) /
           (upper.mass_g + m_l);
  }
  double objective(double a, double r) const {
    const double ru = upper.footprint_radius_mm;
    const double volume_term =
        0.5 * upper.density_g_cm3 * 1e-3 * std::numbers::pi * a * std::pow(r, 4) / upper.mass_g;
    return volume_term + weights.shape * (ru - r) * (ru - r) / (ru * ru) +
           weights.stability * cm(a, r) / (1.0 / (2.0 * a) + a * r * r) +
           weights.amplitude * std::atan(1.0 / (2.0 * a * r));
  }
  bool feasible(double a, double r) const {
    const double h = a * r * r;
    return r >= limits.min_radius_mm && r <= limits.max_radius_mm && h >= limits.min_height_mm &&
           h <= limits.max_total_height_mm && 2.0 * a * cm(a, r) <= limits.margin;
  }
  double sampled_minimum(int n) const {
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      const double r =
          limits.min_radius_mm + (limits.max_radius_mm - limits.min_radius_mm) * i / (n - 1.0);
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

const std::vector<std::pair<std::string, UpperPart>> kUppers = {
    {"candle", {24.66, 30.0, 12.5, 95.0, kPla}},
    {"small light", {3.0, 10.0, 8.0, 30.0, kPla}},
    {"narrow tall", {50.0, 50.0, 6.0, 120.0, kPla}},
    {"wide low", {50.0, 8.0, 45.0, 30.0, kPla}},
};

// Iron-filled PLA, steel- and copper-filled as printed (density × flow).
const double kDenseBases[] = {1.85, 3.13 * 1.15, 3.9 * 1.15};

TEST(FitBaseMaterial, NoDenseSampleBeatsTheCertifiedOptimumWithADenserBase) {
  for (const auto& [name, upper] : kUppers)
    for (double base : kDenseBases) {
      SCOPED_TRACE(name + " on " + std::to_string(base) + " g/cm³");
      const TwoMaterials ref{upper, base};
      const Result<BaseFit> fit = fit_base(upper, base, ref.weights, ref.limits);
      ASSERT_TRUE(fit) << fit.error().message;
      const double a = fit->shape.a_per_mm, r = fit->shape.radius_mm;
      EXPECT_NEAR(fit->objective, ref.objective(a, r), 1e-12);
      EXPECT_NEAR(2.0 * a * ref.cm(a, r), fit->margin_ratio, 1e-12);
      EXPECT_LE(fit->margin_ratio, ref.limits.margin * (1 + 1e-12));
      EXPECT_LE(fit->certified_gap, 1e-9);
      EXPECT_NEAR(fit->real_mass_ratio, ref.base_mass(a, r) / upper.mass_g, 1e-12);
      EXPECT_NEAR(fit->real_mass_ratio, fit->mass_ratio * base / kPla, 1e-12);
      const double sampled = ref.sampled_minimum(1200);
      EXPECT_GE(sampled, fit->objective - fit->certified_gap - 1e-12);
      EXPECT_LE(sampled, fit->objective + 5e-3);
    }
}

TEST(FitBaseMaterial, ADenserBaseNeverMakesEquation23Worse) {
  for (const auto& [name, upper] : kUppers) {
    SCOPED_TRACE(name);
    const BaseLimits limits{.max_radius_mm = 100.0, .max_total_height_mm = 200.0};
    const Result<BaseFit> pla = fit_base(upper, kPla, {}, limits);
    ASSERT_TRUE(pla);
    double previous = pla->objective;
    for (double base : kDenseBases) {
      const Result<BaseFit> dense = fit_base(upper, base, {}, limits);
      ASSERT_TRUE(dense);
      // Within both certificates; strictly better in practice (a lower c_M buys amplitude).
      EXPECT_LT(dense->objective, previous + dense->certified_gap + 1e-12) << base;
      EXPECT_GE(std::atan(2 * dense->shape.a_per_mm * dense->shape.radius_mm),
                std::atan(2 * pla->shape.a_per_mm * pla->shape.radius_mm) - 1e-9);
      previous = dense->objective;
    }
  }
}

TEST(FitBaseMaterial, WithoutAnUpperDensityTheFirstTermIsTheMassRatio) {
  UpperPart upper = kUppers[0].second;
  upper.density_g_cm3 = 0.0;  // the paper's one material: the base's
  const Result<BaseFit> fit =
      fit_base(upper, 3.9, {}, {.max_radius_mm = 100.0, .max_total_height_mm = 200.0});
  ASSERT_TRUE(fit);
  EXPECT_NEAR(fit->mass_ratio, fit->real_mass_ratio, 1e-15);
  upper.density_g_cm3 = -1.0;
  EXPECT_FALSE(fit_base(upper, 3.9, {}, {.max_radius_mm = 100.0, .max_total_height_mm = 200.0}));
}

}  // namespace
}  // namespace rolypoly::design
