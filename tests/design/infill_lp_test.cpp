#include "design/infill_lp.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

namespace rolypoly::design {
namespace {

constexpr double kPla = 1.24e-3;  // g/mm³

// A cube of side `size` centred at c, as a region's infill volume and first moments.
mass::Moments cube(const Vec3& c, double size) {
  mass::Moments m;
  m.zeroth = size * size * size;
  m.first = m.zeroth * c;
  return m;
}

mass::Moments point_mass(double mass_g, const Vec3& at) {
  mass::Moments m;
  m.zeroth = mass_g;
  m.first = mass_g * at;
  return m;
}

// The base L (a = 0.02, r = 25, PLA): m = ½ρπar⁴, centroid ⅔ar² on the axis.
mass::Moments paraboloid_base() {
  const double a = 0.02, r = 25.0;
  return point_mass(0.5 * kPla * std::numbers::pi * a * std::pow(r, 4),
                    Vec3(0, 0, 2.0 / 3.0 * a * r * r));
}

// nx × ny × nz cells of `size` mm, centred on the axis, from height z0 up.
std::vector<mass::Moments> grid(int nx, int ny, int nz, double size, double z0) {
  std::vector<mass::Moments> cells;
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const Vec3 c((i - 0.5 * (nx - 1)) * size, (j - 0.5 * (ny - 1)) * size,
                     z0 + (k + 0.5) * size);
        cells.push_back(cube(c, size));
      }
    }
  }
  return cells;
}

InfillProblem upright_problem(const Vec3& shell_at, double shell_g = 20.0) {
  InfillProblem p;
  p.region_volumes = grid(4, 4, 6, 5.0, 12.5);
  p.movable_fixed_mass = point_mass(shell_g, shell_at);
  p.base_fixed_mass = paraboloid_base();
  p.density_g_mm3 = kPla;
  p.min_fraction = 0.1;
  p.max_fraction = 1.0;
  return p;
}

Vec3 centroid(const mass::Moments& m) { return m.first / m.zeroth; }

// The whole toy's centre of mass for fractions phi, U shifted by s, from the problem alone.
Vec3 center_of_mass(const InfillProblem& p, const std::vector<double>& phi, const Vec2& s) {
  const Vec3 t(s.x(), s.y(), 0.0);
  double mass = p.movable_fixed_mass.zeroth + p.base_fixed_mass.zeroth;
  Vec3 moment =
      p.movable_fixed_mass.first + p.movable_fixed_mass.zeroth * t + p.base_fixed_mass.first;
  for (std::size_t i = 0; i < phi.size(); ++i) {
    const double m = p.density_g_mm3 * phi[i] * p.region_volumes[i].zeroth;
    mass += m;
    moment += p.density_g_mm3 * phi[i] * p.region_volumes[i].first + m * t;
  }
  return moment / mass;
}

std::size_t intermediate_count(const InfillProblem& p, const std::vector<double>& phi) {
  return static_cast<std::size_t>(std::count_if(phi.begin(), phi.end(), [&](double f) {
    return f > p.min_fraction + 1e-9 && f < p.max_fraction - 1e-9;
  }));
}

// Checks the dual certificate: below the plane full, above sparse, at most 3 in between, and
// the plane meets the axis at the centre of mass.
void expect_fills_below_plane(const InfillProblem& p, const InfillSolution& s) {
  const Vec3 t(s.shift_mm.x(), s.shift_mm.y(), 0.0);
  const Vec3& n = s.fill_plane_normal;
  EXPECT_NEAR(n.norm(), 1.0, 1e-12);
  EXPECT_GT(n.z(), 0.0);
  EXPECT_NEAR(s.fill_plane_offset_mm / n.z(), s.center_of_mass_mm.z(), 1e-6);
  for (std::size_t i = 0; i < p.region_volumes.size(); ++i) {
    const double side = n.dot(centroid(p.region_volumes[i]) + t) - s.fill_plane_offset_mm;
    if (side < -1e-6) {
      EXPECT_NEAR(s.fractions[i], p.max_fraction, 1e-9) << "region " << i;
    } else if (side > 1e-6) {
      EXPECT_NEAR(s.fractions[i], p.min_fraction, 1e-9) << "region " << i;
    }
  }
  EXPECT_LE(intermediate_count(p, s.fractions), 3u);
}

void expect_consistent(const InfillProblem& p, const InfillSolution& s) {
  ASSERT_EQ(s.fractions.size(), p.region_volumes.size());
  for (double f : s.fractions) {
    EXPECT_GE(f, p.min_fraction);
    EXPECT_LE(f, p.max_fraction);
  }
  const Vec3 cm = center_of_mass(p, s.fractions, s.shift_mm);
  EXPECT_NEAR((cm - s.center_of_mass_mm).norm(), 0.0, 1e-9);
  EXPECT_LE(cm.head<2>().norm(), p.axis_tolerance_mm);
}

TEST(InfillLp, SymmetricToyStaysOnTheAxisAndFillsFromTheBottom) {
  const InfillProblem p = upright_problem(Vec3(0, 0, 45));
  const Result<InfillSolution> s = solve_infill(p);
  ASSERT_TRUE(s.ok()) << s.error().message;
  expect_consistent(p, *s);
  expect_fills_below_plane(p, *s);
  EXPECT_EQ(s->shift_mm, Vec2::Zero());
  EXPECT_LE(s->center_of_mass_mm.head<2>().norm(), 1e-6);
  // Lower cells are never sparser than higher ones.
  for (std::size_t i = 0; i < p.region_volumes.size(); ++i) {
    for (std::size_t j = 0; j < p.region_volumes.size(); ++j) {
      if (centroid(p.region_volumes[i]).z() < centroid(p.region_volumes[j]).z() - 1e-9) {
        EXPECT_GE(s->fractions[i], s->fractions[j] - 1e-9);
      }
    }
  }
  EXPECT_NEAR(s->fractions.front(), p.max_fraction, 1e-12);  // bottom layer full
  EXPECT_NEAR(s->fractions.back(), p.min_fraction, 1e-12);   // top layer sparse
  EXPECT_LE(s->distinct_levels, 4u);
}

TEST(InfillLp, HeavierOnOneSideIsBalancedOntoTheAxisByDensities) {
  const InfillProblem p = upright_problem(Vec3(1.0, -0.3, 45));
  const Result<InfillSolution> s = solve_infill(p);
  ASSERT_TRUE(s.ok()) << s.error().message;
  expect_consistent(p, *s);
  expect_fills_below_plane(p, *s);
  EXPECT_EQ(s->shift_mm, Vec2::Zero());  // densities suffice, U stays put
  // The fill plane tilts up on the light side (−x, +y) to put more material there.
  EXPECT_GT(s->fill_plane_normal.x(), 1e-3);
  EXPECT_LT(s->fill_plane_normal.y(), -1e-4);
  EXPECT_LE(s->distinct_levels, 5u);
  // It cost height: the centre of mass is higher than for the symmetric toy.
  const Result<InfillSolution> symmetric = solve_infill(upright_problem(Vec3(0, 0, 45)));
  ASSERT_TRUE(symmetric.ok());
  EXPECT_GT(s->center_of_mass_mm.z(), symmetric->center_of_mass_mm.z());
}

// Small random problems solved exactly by enumeration: the optimum of a linear-fractional
// objective over {box, two equations} is at a vertex, and a vertex has every region at a
// bound except at most two, which the two equations then determine.
struct Enumerated {
  double best_height = std::numeric_limits<double>::infinity();
  double best_random = std::numeric_limits<double>::infinity();
};

Enumerated enumerate(const InfillProblem& p, std::mt19937& rng) {
  const std::size_t n = p.region_volumes.size();
  const double rho = p.density_g_mm3;
  Enumerated out;
  auto try_free_pair = [&](std::vector<double>& phi, std::size_t a, std::size_t b) -> bool {
    // Solve the two axis equations for φ_a, φ_b with the others fixed.
    Vec3 f = p.movable_fixed_mass.first + p.base_fixed_mass.first;
    for (std::size_t i = 0; i < n; ++i) {
      if (i != a && i != b) f += rho * phi[i] * p.region_volumes[i].first;
    }
    Eigen::Matrix2d m;
    m << rho * p.region_volumes[a].first.x(), rho * p.region_volumes[b].first.x(),
        rho * p.region_volumes[a].first.y(), rho * p.region_volumes[b].first.y();
    if (std::abs(m.determinant()) < 1e-12) return false;
    const Eigen::Vector2d x = m.inverse() * Eigen::Vector2d(-f.x(), -f.y());
    if (x[0] < p.min_fraction - 1e-12 || x[0] > p.max_fraction + 1e-12) return false;
    if (x[1] < p.min_fraction - 1e-12 || x[1] > p.max_fraction + 1e-12) return false;
    phi[a] = x[0];
    phi[b] = x[1];
    return true;
  };
  std::vector<double> phi(n);
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = a + 1; b < n; ++b) {
      for (unsigned mask = 0; mask < (1u << n); ++mask) {
        if (mask & ((1u << a) | (1u << b))) continue;
        for (std::size_t i = 0; i < n; ++i)
          phi[i] = (mask >> i) & 1u ? p.max_fraction : p.min_fraction;
        if (try_free_pair(phi, a, b)) {
          out.best_height = std::min(out.best_height, center_of_mass(p, phi, Vec2::Zero()).z());
        }
      }
    }
  }
  std::uniform_real_distribution<double> u(p.min_fraction, p.max_fraction);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  for (int k = 0; k < 200000; ++k) {
    for (double& f : phi) f = u(rng);
    const std::size_t a = pick(rng), b = pick(rng);
    if (a != b && try_free_pair(phi, a, b)) {
      out.best_random = std::min(out.best_random, center_of_mass(p, phi, Vec2::Zero()).z());
    }
  }
  return out;
}

// Random regions, and a shell placed so that some random fractions balance them: feasible.
InfillProblem random_problem(std::mt19937& rng, std::size_t regions) {
  std::uniform_real_distribution<double> xy(-12.0, 12.0), z(14.0, 50.0), size(3.0, 7.0);
  InfillProblem p;
  p.density_g_mm3 = kPla;
  p.min_fraction = 0.15;
  p.max_fraction = 0.95;
  std::uniform_real_distribution<double> fraction(p.min_fraction, p.max_fraction);
  Vec3 moment = Vec3::Zero();
  for (std::size_t i = 0; i < regions; ++i) {
    p.region_volumes.push_back(cube(Vec3(xy(rng), xy(rng), z(rng)), size(rng)));
    moment += kPla * fraction(rng) * p.region_volumes.back().first;
  }
  const double shell_g = 4.0;
  p.movable_fixed_mass =
      point_mass(shell_g, Vec3(-moment.x() / shell_g, -moment.y() / shell_g, 35.0));
  p.base_fixed_mass = paraboloid_base();
  return p;
}

TEST(InfillLp, NoBoundCombinationOrRandomFeasiblePointIsLower) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 6; ++trial) {
    SCOPED_TRACE(trial);
    const InfillProblem p = random_problem(rng, 12);
    for (FractionalMethod method :
         {FractionalMethod::kDinkelbach, FractionalMethod::kCharnesCooper}) {
      InfillProblem q = p;
      q.method = method;
      const Result<InfillSolution> s = solve_infill(q);
      ASSERT_TRUE(s.ok()) << s.error().message;
      expect_consistent(q, *s);
      EXPECT_EQ(s->shift_mm, Vec2::Zero());
      expect_fills_below_plane(q, *s);
      const Enumerated e = enumerate(q, rng);
      EXPECT_LE(s->center_of_mass_mm.z(), e.best_height + 1e-9);
      EXPECT_GE(s->center_of_mass_mm.z(), e.best_height - 1e-6);  // and it is a vertex optimum
      EXPECT_LE(s->center_of_mass_mm.z(), e.best_random + 1e-9);
    }
  }
}

TEST(InfillLp, OutOfReachOfTheDensitiesUIsShiftedByTheLeastL1Amount) {
  // A heavy knob at +x that no density pattern of narrow bounds can balance.
  InfillProblem p = upright_problem(Vec3(9.0, 0.0, 45), 30.0);
  p.region_volumes = grid(3, 2, 2, 5.0, 12.5);  // 12 regions, symmetric in y
  p.min_fraction = 0.2;
  p.max_fraction = 0.4;
  const Result<InfillSolution> s = solve_infill(p);
  ASSERT_TRUE(s.ok()) << s.error().message;
  expect_consistent(p, *s);
  EXPECT_LT(s->shift_mm.x(), -1.0);
  EXPECT_NEAR(s->shift_mm.y(), 0.0, 1e-9);
  // The least shift over every bound combination (|f_x|/m_U is quasi-linear in φ, so its
  // minimum over the box is at a vertex).
  const std::size_t n = p.region_volumes.size();
  double least = std::numeric_limits<double>::infinity();
  for (unsigned mask = 0; mask < (1u << n); ++mask) {
    double mass_u = p.movable_fixed_mass.zeroth;
    double fx = p.movable_fixed_mass.first.x() + p.base_fixed_mass.first.x();
    for (std::size_t i = 0; i < n; ++i) {
      const double phi = (mask >> i) & 1u ? p.max_fraction : p.min_fraction;
      mass_u += p.density_g_mm3 * phi * p.region_volumes[i].zeroth;
      fx += p.density_g_mm3 * phi * p.region_volumes[i].first.x();
    }
    least = std::min(least, std::abs(fx) / mass_u);
  }
  EXPECT_NEAR(s->shift_mm.norm(), least, 1e-6 * least);
  // With U there, the densities still fill from the bottom.
  expect_fills_below_plane(p, *s);
}

TEST(InfillLp, BothFormulationsFindTheSameOptimum) {
  std::mt19937 rng(11);
  std::vector<InfillProblem> problems = {
      upright_problem(Vec3(0, 0, 45)), upright_problem(Vec3(1.0, -0.3, 45)),
      upright_problem(Vec3(9.0, 0.0, 45), 60.0), random_problem(rng, 200)};
  for (std::size_t k = 0; k < problems.size(); ++k) {
    SCOPED_TRACE(k);
    InfillProblem cc = problems[k];
    cc.method = FractionalMethod::kCharnesCooper;
    const Result<InfillSolution> a = solve_infill(problems[k]);
    const Result<InfillSolution> b = solve_infill(cc);
    ASSERT_TRUE(a.ok()) << a.error().message;
    ASSERT_TRUE(b.ok()) << b.error().message;
    expect_consistent(problems[k], *a);
    expect_consistent(cc, *b);
    EXPECT_NEAR(a->center_of_mass_mm.z(), b->center_of_mass_mm.z(), 1e-7);
    EXPECT_NEAR((a->shift_mm - b->shift_mm).norm(), 0.0, 1e-6);
  }
}

TEST(InfillLp, ThousandsOfRegionsUseFewDistinctLevels) {
  InfillProblem p = upright_problem(Vec3(2.0, 1.0, 60));
  p.region_volumes = grid(12, 12, 16, 2.0, 12.5);
  const Result<InfillSolution> s = solve_infill(p);
  ASSERT_TRUE(s.ok()) << s.error().message;
  expect_consistent(p, *s);
  expect_fills_below_plane(p, *s);
  EXPECT_LE(s->distinct_levels, 4u);
  // Regression: with GLPK's default scaling and tolerances the Charnes–Cooper LP stopped
  // 0.7 mm above the optimum on this problem.
  InfillProblem cc = p;
  cc.method = FractionalMethod::kCharnesCooper;
  const Result<InfillSolution> c = solve_infill(cc);
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_NEAR(c->center_of_mass_mm.z(), s->center_of_mass_mm.z(), 1e-7);
}

TEST(InfillLp, WithoutRegionsOnlyAShiftIsLeft) {
  InfillProblem p = upright_problem(Vec3(2.0, -1.0, 45));
  p.region_volumes.clear();
  const Result<InfillSolution> s = solve_infill(p);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_TRUE(s->fractions.empty());
  EXPECT_EQ(s->distinct_levels, 0u);
  EXPECT_EQ(s->lp_iterations, 0u);
  // Only U's shell moves: s = −(its offset) here, the base being on the axis.
  EXPECT_NEAR((s->shift_mm - Vec2(-2.0, 1.0)).norm(), 0.0, 1e-12);
  EXPECT_LE(s->center_of_mass_mm.head<2>().norm(), 1e-12);
  EXPECT_NEAR(s->total_mass_g, 20.0 + paraboloid_base().zeroth, 1e-12);

  InfillProblem centred = upright_problem(Vec3(0, 0, 45));
  centred.region_volumes.clear();
  const Result<InfillSolution> c = solve_infill(centred);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->shift_mm, Vec2::Zero());
}

TEST(InfillLp, AnUnmovableOffAxisToyIsInfeasibleAndBadInputIsRefused) {
  InfillProblem p;
  p.base_fixed_mass = point_mass(10.0, Vec3(1.0, 0.0, 5.0));
  p.density_g_mm3 = kPla;
  const Result<InfillSolution> s = solve_infill(p);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().code, ErrorCode::kInfeasible);

  InfillProblem bad = upright_problem(Vec3(0, 0, 45));
  bad.min_fraction = 0.8;
  bad.max_fraction = 0.5;
  EXPECT_EQ(solve_infill(bad).error().code, ErrorCode::kInvalidArgument);
  bad = upright_problem(Vec3(0, 0, 45));
  bad.density_g_mm3 = -1.0;
  EXPECT_EQ(solve_infill(bad).error().code, ErrorCode::kInvalidArgument);
  bad = upright_problem(Vec3(0, 0, 45));
  bad.region_volumes[3].zeroth = NAN;
  EXPECT_EQ(solve_infill(bad).error().code, ErrorCode::kInvalidArgument);
}

}  // namespace
}  // namespace rolypoly::design
