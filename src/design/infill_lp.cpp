#include "design/infill_lp.h"

#include <fmt/format.h>
#include <glpk.h>

#include "core/glpk_support.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

// Region i weighs w_i φ_i (w_i = ρV_i) with first moment g_i φ_i (g_i = ρF_i). With the fixed
// parts' mass m0 and moment f0, the centre of mass is (f0 + Σ g_i φ_i) / (m0 + Σ w_i φ_i): the
// axis conditions are two linear equations and the height is linear-fractional.
//
// Dinkelbach (the default): λ ← c_z(φ) after each LP  min Σ (g_iz − λ w_i) φ_i  over the box
// and the two axis rows. Each LP has two rows and n bounded columns, and the next one starts
// from the last basis; the dual simplex with the long-step (bound-flipping) ratio test flips
// whole groups of regions per iteration. It stops when an LP no longer lowers the ratio, which
// happens at the LP optimum of the ratio after a handful of LPs (convergence is superlinear and
// finite, the optimum being a vertex). Charnes–Cooper puts y = φ s, s = 1/mass into one LP, but
// needs a row per region (y_i ≤ φ_max s), so its simplex works on an (n+3)-row basis. Measured
// (GLPK 5.0, one core, same optimum): 96 regions 0.2 ms vs 0.7 ms; 2 304 regions 2–8 ms vs
// 0.3–0.5 s; 12 000 regions 25–35 ms vs 6–10 s; 36 000 regions 50 ms vs ~40 s. Charnes–Cooper
// stays available as a cross-check (the tests compare the two).
//
// The reduced costs of the last LP are w_i (z_i − λ − π_x x_i − π_y y_i), (x_i, y_i, z_i) the
// region's centroid, π the axis rows' duals: regions below the plane z = λ + π_x x + π_y y are
// full, above it sparse, and only regions on it (at most two, the basic ones) in between.

namespace rolypoly::design {
namespace {

// The problem in grams and millimetres, U possibly shifted.
struct Data {
  std::vector<double> w;    // ρ V_i
  std::vector<Vec3> g;      // ρ F_i
  double fixed_mass = 0.0;  // movable + base
  Vec3 fixed_moment = Vec3::Zero();
  double movable_mass = 0.0;
  double lo = 0.0, hi = 1.0;
  double mass_scale = 1.0;    // M: the toy's mass at full density
  double length_scale = 1.0;  // L: its size

  std::size_t n() const { return w.size(); }
  double mass(const std::vector<double>& phi) const {
    double m = fixed_mass;
    for (std::size_t i = 0; i < n(); ++i) m += w[i] * phi[i];
    return m;
  }
  Vec3 moment(const std::vector<double>& phi) const {
    Vec3 f = fixed_moment;
    for (std::size_t i = 0; i < n(); ++i) f += g[i] * phi[i];
    return f;
  }
  double upper_mass(const std::vector<double>& phi) const {
    double m = movable_mass;
    for (std::size_t i = 0; i < n(); ++i) m += w[i] * phi[i];
    return m;
  }
  Data shifted(const Vec2& s) const {
    Data d = *this;
    const Vec3 t(s.x(), s.y(), 0.0);
    for (std::size_t i = 0; i < n(); ++i) d.g[i] += w[i] * t;
    d.fixed_moment += movable_mass * t;
    return d;
  }
};

struct Solved {
  std::vector<double> phi;
  Vec3 plane_normal = Vec3::UnitZ();
  double plane_offset = 0.0;
};

struct LpOutcome {
  LpStatus status = LpStatus::kFailed;
  std::optional<Solved> solved;
};

void snap_to_bounds(std::vector<double>& phi, double lo, double hi) {
  for (double& p : phi) {
    p = std::clamp(p, lo, hi);
    if (p - lo <= 1e-9) p = lo;
    if (hi - p <= 1e-9) p = hi;
  }
}

Solved plane_from_duals(std::vector<double> phi, double lambda_mm, double pi_x, double pi_y) {
  // z − π_x x − π_y y = λ, normalised.
  const Vec3 n(-pi_x, -pi_y, 1.0);
  const double norm = n.norm();
  return Solved{std::move(phi), n / norm, lambda_mm / norm};
}

// Columns 1..n: φ_i; n+1..n+4: e_x⁺, e_x⁻, e_y⁺, e_y⁻ (the L1 residuals, fixed at 0 for the
// main LP). Rows 1, 2: the x and y first moments, scaled by 1/(M L).
class DinkelbachLp {
 public:
  explicit DinkelbachLp(const Data& d) : d_(d), lp_(glp_create_prob()) {
    const std::size_t n = d.n();
    const double s = 1.0 / (d.mass_scale * d.length_scale);
    glp_set_obj_dir(lp_.get(), GLP_MIN);
    glp_add_rows(lp_.get(), 2);
    glp_add_cols(lp_.get(), static_cast<int>(n + 4));
    for (int r = 1; r <= 2; ++r) {
      const double rhs = -d.fixed_moment[r - 1] * s;
      glp_set_row_bnds(lp_.get(), r, GLP_FX, rhs, rhs);
    }
    std::vector<int> ia(1), ja(1);
    std::vector<double> ar(1);
    for (std::size_t i = 0; i < n; ++i) {
      const int col = static_cast<int>(i + 1);
      if (d.hi > d.lo) {
        glp_set_col_bnds(lp_.get(), col, GLP_DB, d.lo, d.hi);
      } else {
        glp_set_col_bnds(lp_.get(), col, GLP_FX, d.lo, d.lo);
      }
      for (int r = 1; r <= 2; ++r) {
        const double v = d.g[i][r - 1] * s;
        if (v == 0.0) continue;
        ia.push_back(r);
        ja.push_back(col);
        ar.push_back(v);
      }
    }
    for (int k = 0; k < 4; ++k) {
      const int col = static_cast<int>(n + 1 + k);
      glp_set_col_bnds(lp_.get(), col, GLP_FX, 0.0, 0.0);
      ia.push_back(k < 2 ? 1 : 2);
      ja.push_back(col);
      ar.push_back(k % 2 == 0 ? -1.0 : 1.0);
    }
    glp_load_matrix(lp_.get(), static_cast<int>(ia.size() - 1), ia.data(), ja.data(), ar.data());
    glp_scale_prob(lp_.get(), GLP_SF_AUTO);
    double w_sum = 0.0;
    for (double w : d.w) w_sum += w;
    obj_scale_ = w_sum > 0.0 ? static_cast<double>(n) * d.mass_scale / w_sum : 1.0;
  }

  std::vector<double> phi() const {
    std::vector<double> p(d_.n());
    for (std::size_t i = 0; i < p.size(); ++i)
      p[i] = glp_get_col_prim(lp_.get(), static_cast<int>(i + 1));
    snap_to_bounds(p, d_.lo, d_.hi);
    return p;
  }

  // Lowest centre of mass with the centre of mass on the axis.
  LpOutcome minimise_height() {
    set_residuals_free(false);
    const Data& d = d_;
    const double s = obj_scale_ / (d.mass_scale * d.length_scale);
    auto height = [&](const std::vector<double>& p) { return d.moment(p).z() / d.mass(p); };
    std::vector<double> mid(d.n(), 0.5 * (d.lo + d.hi));
    double lambda = height(mid);
    double best = std::numeric_limits<double>::infinity();
    std::vector<double> best_phi;
    double pi_x = 0.0, pi_y = 0.0, plane_lambda = lambda;
    for (int k = 0; k < kMaxRounds; ++k) {
      for (std::size_t i = 0; i < d.n(); ++i) {
        glp_set_obj_coef(lp_.get(), static_cast<int>(i + 1), (d.g[i].z() - lambda * d.w[i]) * s);
      }
      const LpStatus status = run_simplex(lp_.get(), d.n(), GLP_DUALP);
      if (status != LpStatus::kOptimal) return {status, std::nullopt};
      std::vector<double> p = phi();
      const double ratio = height(p);
      const bool improved = ratio < best - 1e-12 * d.length_scale;
      if (ratio < best) {
        best = ratio;
        best_phi = std::move(p);
      }
      // The duals of the LP at λ = the best ratio certify best_phi (it attains that LP's
      // optimum, 0, so complementary slackness holds for it too).
      plane_lambda = lambda;
      pi_x = glp_get_row_dual(lp_.get(), 1) / obj_scale_;
      pi_y = glp_get_row_dual(lp_.get(), 2) / obj_scale_;
      // The first λ is not a ratio the LP can reach; from the second on, no improvement
      // means the LP optimum: min Σ(g_z − λw)φ = 0 at λ = the best ratio.
      if (k >= 1 && !improved) break;
      lambda = ratio;
    }
    return {LpStatus::kOptimal, plane_from_duals(std::move(best_phi), plane_lambda, pi_x, pi_y)};
  }

  // Fractions that need the smallest shift of U, ‖s‖₁ = (|f_x| + |f_y|) / m_U(φ), by the same
  // iteration: min Σ e − μ m_U(φ) / (M L).
  std::optional<std::vector<double>> minimise_shift() {
    set_residuals_free(true);
    const Data& d = d_;
    const double s = obj_scale_ / (d.mass_scale * d.length_scale);
    auto shift_norm = [&](const std::vector<double>& p) {
      const Vec3 f = d.moment(p);
      return (std::abs(f.x()) + std::abs(f.y())) / d.upper_mass(p);
    };
    for (int k = 0; k < 4; ++k)
      glp_set_obj_coef(lp_.get(), static_cast<int>(d.n() + 1 + k), obj_scale_);
    double mu = 0.0;
    double best = std::numeric_limits<double>::infinity();
    std::vector<double> best_phi;
    for (int k = 0; k < kMaxRounds; ++k) {
      for (std::size_t i = 0; i < d.n(); ++i) {
        glp_set_obj_coef(lp_.get(), static_cast<int>(i + 1), -mu * d.w[i] * s);
      }
      if (run_simplex(lp_.get(), d.n(), GLP_DUALP) != LpStatus::kOptimal) return std::nullopt;
      std::vector<double> p = phi();
      const double ratio = shift_norm(p);
      const bool improved = ratio < best - 1e-12 * d.length_scale;
      if (ratio < best) {
        best = ratio;
        best_phi = std::move(p);
      }
      if (k >= 1 && !improved) break;
      mu = ratio;
    }
    return best_phi;
  }

  std::size_t iterations() const { return static_cast<std::size_t>(glp_get_it_cnt(lp_.get())); }

 private:
  static constexpr int kMaxRounds = 100;

  void set_residuals_free(bool free) {
    for (int k = 0; k < 4; ++k) {
      const int col = static_cast<int>(d_.n() + 1 + k);
      if (free) {
        glp_set_col_bnds(lp_.get(), col, GLP_LO, 0.0, 0.0);
      } else {
        glp_set_col_bnds(lp_.get(), col, GLP_FX, 0.0, 0.0);
        glp_set_obj_coef(lp_.get(), col, 0.0);
      }
    }
  }

  const Data& d_;
  Lp lp_;
  double obj_scale_ = 1.0;  // as in charnes_cooper()
};

// One LP in z'_i = (φ_i − φ_min)·s', s' = M/mass (Charnes–Cooper), columns 1..n: z', n+1: s'.
// Rows 1: mass·s'/M = 1; 2, 3: x and y moments = 0; 3+i: z'_i − (φ_max − φ_min) s' ≤ 0.
LpOutcome charnes_cooper(const Data& d, std::size_t& iterations) {
  const std::size_t n = d.n();
  const double m_scale = 1.0 / d.mass_scale;
  const double f_scale = 1.0 / (d.mass_scale * d.length_scale);
  Lp lp(glp_create_prob());
  glp_set_obj_dir(lp.get(), GLP_MIN);
  glp_add_rows(lp.get(), static_cast<int>(3 + n));
  glp_add_cols(lp.get(), static_cast<int>(n + 1));
  glp_set_row_bnds(lp.get(), 1, GLP_FX, 1.0, 1.0);
  glp_set_row_bnds(lp.get(), 2, GLP_FX, 0.0, 0.0);
  glp_set_row_bnds(lp.get(), 3, GLP_FX, 0.0, 0.0);
  double w_sum = 0.0;
  Vec3 g_sum = Vec3::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    w_sum += d.w[i];
    g_sum += d.g[i];
  }
  const double range = d.hi - d.lo;
  // A region's reduced cost is its share of the mass times (height − optimum)/L, about 1/n:
  // scaled by the mean region's inverse share, so that GLPK's absolute dual tolerance (1e-7)
  // does not stop the simplex early (it does, by millimetres, for thousands of regions).
  const double obj_scale = w_sum > 0.0 ? static_cast<double>(n) * d.mass_scale / w_sum : 1.0;
  std::vector<int> ia(1), ja(1);
  std::vector<double> ar(1);
  auto add = [&](int r, int c, double v) {
    if (v == 0.0) return;
    ia.push_back(r);
    ja.push_back(c);
    ar.push_back(v);
  };
  const int s_col = static_cast<int>(n + 1);
  for (std::size_t i = 0; i < n; ++i) {
    const int col = static_cast<int>(i + 1);
    const int row = static_cast<int>(4 + i);
    glp_set_col_bnds(lp.get(), col, GLP_LO, 0.0, 0.0);
    glp_set_obj_coef(lp.get(), col, d.g[i].z() * f_scale * obj_scale);
    add(1, col, d.w[i] * m_scale);
    add(2, col, d.g[i].x() * f_scale);
    add(3, col, d.g[i].y() * f_scale);
    glp_set_row_bnds(lp.get(), row, GLP_UP, 0.0, 0.0);
    add(row, col, 1.0);
    add(row, s_col, -range);
  }
  const Vec3 f_lo = d.fixed_moment + d.lo * g_sum;
  glp_set_col_bnds(lp.get(), s_col, GLP_LO, 0.0, 0.0);
  glp_set_obj_coef(lp.get(), s_col, f_lo.z() * f_scale * obj_scale);
  add(1, s_col, (d.fixed_mass + d.lo * w_sum) * m_scale);
  add(2, s_col, f_lo.x() * f_scale);
  add(3, s_col, f_lo.y() * f_scale);
  // Rows and columns are scaled by hand; GLPK's own scaling, on top, made the simplex stop
  // short of the optimum (measured: by 0.1–1 mm with 2 000–12 000 regions).
  glp_load_matrix(lp.get(), static_cast<int>(ia.size() - 1), ia.data(), ja.data(), ar.data());
  const LpStatus status = run_simplex(lp.get(), n, GLP_PRIMAL);
  iterations += static_cast<std::size_t>(glp_get_it_cnt(lp.get()));
  if (status != LpStatus::kOptimal) return {status, std::nullopt};
  const double s = glp_get_col_prim(lp.get(), s_col);
  if (!(s > 0.0)) return {LpStatus::kFailed, std::nullopt};
  std::vector<double> phi(n);
  for (std::size_t i = 0; i < n; ++i) {
    phi[i] = d.lo + glp_get_col_prim(lp.get(), static_cast<int>(i + 1)) / s;
  }
  snap_to_bounds(phi, d.lo, d.hi);
  // For a region strictly between its bounds the reduced cost of z'_i vanishes:
  // g_iz/(ML) − π_m w_i/M − π_x g_ix/(ML) − π_y g_iy/(ML) = 0, so z = π_m L + π_x x + π_y y.
  const double pi_m = glp_get_row_dual(lp.get(), 1) / obj_scale;
  return {LpStatus::kOptimal, plane_from_duals(std::move(phi), pi_m * d.length_scale,
                                               glp_get_row_dual(lp.get(), 2) / obj_scale,
                                               glp_get_row_dual(lp.get(), 3) / obj_scale)};
}

LpOutcome lowest_on_axis(const Data& d, FractionalMethod method, std::size_t& iterations) {
  if (method == FractionalMethod::kCharnesCooper) return charnes_cooper(d, iterations);
  DinkelbachLp lp(d);
  LpOutcome out = lp.minimise_height();
  iterations += lp.iterations();
  return out;
}

std::size_t count_levels(std::vector<double> phi) {
  std::sort(phi.begin(), phi.end());
  std::size_t levels = 0;
  for (std::size_t i = 0; i < phi.size(); ++i) {
    if (i == 0 || phi[i] - phi[i - 1] > 1e-6) ++levels;
  }
  return levels;
}

bool finite(const Vec3& v) { return v.allFinite(); }

Error solver_failure(const char* what) {
  return make_error(
      ErrorCode::kInfeasible,
      fmt::format("the infill LP solver failed ({}); try a coarser region grid", what));
}

}  // namespace

Result<InfillSolution> solve_infill(const InfillProblem& problem) {
  const InfillProblem& p = problem;
  if (!(std::isfinite(p.density_g_mm3) && p.density_g_mm3 > 0.0)) {
    return make_error(ErrorCode::kInvalidArgument, "the material density must be positive");
  }
  if (!(std::isfinite(p.min_fraction) && std::isfinite(p.max_fraction) && p.min_fraction >= 0.0 &&
        p.min_fraction <= p.max_fraction && p.max_fraction <= 1.0)) {
    return make_error(ErrorCode::kInvalidArgument,
                      fmt::format("the infill bounds [{}, {}] must satisfy 0 ≤ min ≤ max ≤ 1",
                                  p.min_fraction, p.max_fraction));
  }
  if (!(std::isfinite(p.axis_tolerance_mm) && p.axis_tolerance_mm > 0.0)) {
    return make_error(ErrorCode::kInvalidArgument, "the axis tolerance must be positive");
  }
  for (const mass::Moments* m : {&p.movable_fixed_mass, &p.base_fixed_mass}) {
    if (!(std::isfinite(m->zeroth) && m->zeroth >= 0.0 && finite(m->first))) {
      return make_error(ErrorCode::kInvalidArgument,
                        "a fixed part has a negative or non-finite mass");
    }
  }

  Data d;
  const std::size_t n = p.region_volumes.size();
  d.w.resize(n);
  d.g.resize(n);
  d.lo = p.min_fraction;
  d.hi = p.max_fraction;
  double full_mass = p.movable_fixed_mass.zeroth + p.base_fixed_mass.zeroth;
  double extent = 1.0;
  for (std::size_t i = 0; i < n; ++i) {
    const mass::Moments& r = p.region_volumes[i];
    if (!(std::isfinite(r.zeroth) && r.zeroth >= 0.0 && finite(r.first))) {
      return make_error(ErrorCode::kInvalidArgument, "a region has a negative or non-finite volume",
                        fmt::format("region {}", i));
    }
    d.w[i] = p.density_g_mm3 * r.zeroth;
    d.g[i] = p.density_g_mm3 * r.first;
    full_mass += d.w[i] * d.hi;
    if (r.zeroth > 0.0) extent = std::max(extent, (r.first / r.zeroth).cwiseAbs().maxCoeff());
  }
  d.fixed_mass = p.movable_fixed_mass.zeroth + p.base_fixed_mass.zeroth;
  d.fixed_moment = p.movable_fixed_mass.first + p.base_fixed_mass.first;
  d.movable_mass = p.movable_fixed_mass.zeroth;
  for (const mass::Moments* m : {&p.movable_fixed_mass, &p.base_fixed_mass}) {
    if (m->zeroth > 0.0) extent = std::max(extent, (m->first / m->zeroth).cwiseAbs().maxCoeff());
  }
  d.mass_scale = full_mass;
  d.length_scale = extent;
  const std::vector<double> lowest(n, d.lo);
  if (!(d.mass(lowest) > 0.0)) {
    return make_error(ErrorCode::kInvalidArgument, "the toy has no mass at the minimum infill");
  }

  QuietGlpk quiet;
  InfillSolution out;
  Vec2 shift = Vec2::Zero();
  Data solved_data = d;
  std::optional<Solved> solved;
  if (n > 0) {
    LpOutcome first = lowest_on_axis(d, p.method, out.lp_iterations);
    if (first.status == LpStatus::kFailed) return solver_failure("centre-of-mass LP");
    if (first.status == LpStatus::kOptimal) solved = std::move(first.solved);
  }

  if (!solved) {
    // No fractions put the centre of mass on the axis (or there are no regions): take those
    // needing the least shift of U, and move U by it.
    std::vector<double> phi = lowest;
    if (n > 0) {
      DinkelbachLp lp(d);
      std::optional<std::vector<double>> closest = lp.minimise_shift();
      out.lp_iterations += lp.iterations();
      if (!closest) return solver_failure("closest-fractions LP");
      phi = std::move(*closest);
    }
    const double upper_mass = d.upper_mass(phi);
    if (!(upper_mass > 0.0)) {
      return make_error(ErrorCode::kInfeasible,
                        "the centre of mass is off the axis and the upper part has no mass to "
                        "move onto it");
    }
    const Vec3 f = d.moment(phi);
    const Vec2 minimal(-f.x() / upper_mass, -f.y() / upper_mass);
    if (n == 0) {
      shift = minimal;
      solved_data = d.shifted(minimal);
      solved = Solved{phi, Vec3::UnitZ(), solved_data.moment(phi).z() / solved_data.mass(phi)};
    } else {
      // The shifts that some fractions make feasible form a convex set (the image of the box
      // under a linear-fractional map); the minimal one is on its edge, where the LP may find
      // it a hair infeasible. Step towards the shift of the middle fractions if it does.
      std::vector<double> mid(n, 0.5 * (d.lo + d.hi));
      const Vec3 f_mid = d.moment(mid);
      const Vec2 interior(-f_mid.x() / d.upper_mass(mid), -f_mid.y() / d.upper_mass(mid));
      for (double step : {0.0, 1e-9, 1e-7, 1e-5, 1e-3}) {
        const Vec2 s = minimal + step * (interior - minimal);
        const Data moved = d.shifted(s);
        LpOutcome again = lowest_on_axis(moved, p.method, out.lp_iterations);
        if (again.status == LpStatus::kFailed)
          return solver_failure("centre-of-mass LP, U shifted");
        if (again.status == LpStatus::kOptimal) {
          shift = s;
          solved_data = moved;
          solved = std::move(again.solved);
          break;
        }
      }
      if (!solved) return solver_failure("no fractions reach the axis even with U shifted");
    }
  }

  out.fractions = std::move(solved->phi);
  out.fill_plane_normal = solved->plane_normal;
  out.fill_plane_offset_mm = solved->plane_offset;
  double mass = solved_data.mass(out.fractions);
  Vec3 cm = solved_data.moment(out.fractions) / mass;
  // The LP meets the axis rows to its feasibility tolerance (~1e-7 of the scaled moments);
  // anything left beyond the user's tolerance is taken up by a last shift of U.
  if (cm.head<2>().norm() > 0.1 * p.axis_tolerance_mm) {
    const double upper_mass = solved_data.upper_mass(out.fractions);
    if (upper_mass > 0.0) {
      const Vec2 fix = -cm.head<2>() * (mass / upper_mass);
      shift += fix;
      solved_data = solved_data.shifted(fix);
      cm = solved_data.moment(out.fractions) / mass;
    }
  }
  if (cm.head<2>().norm() > p.axis_tolerance_mm) {
    return make_error(
        ErrorCode::kInfeasible,
        fmt::format("the centre of mass stays {:.3f} mm off the axis", cm.head<2>().norm()));
  }
  out.center_of_mass_mm = cm;
  out.shift_mm = shift;
  out.total_mass_g = mass;
  out.distinct_levels = count_levels(out.fractions);
  return out;
}

}  // namespace rolypoly::design
