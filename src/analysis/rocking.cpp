#include "analysis/rocking.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>

#include "analysis/tilt.h"

namespace rolypoly::analysis {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// h, h′, h″ over θ ∈ [−π, π), periodic, tabulated and linearly interpolated.
class Profile {
 public:
  Profile(const ToyModel& model, const ConvexHull& hull, double azimuth_rad, double step_rad,
          double sigma_rad) {
    n_ = static_cast<int>(std::lround(2 * std::numbers::pi / step_rad));
    step_ = 2 * std::numbers::pi / n_;
    std::vector<double> raw(n_);
    std::uint32_t hint = support(hull, Vec3(0, 0, -1), model.whole.center_of_mass_mm, 0).vertex;
    for (int k = 0; k < n_; ++k) {
      const double theta = -std::numbers::pi + k * step_;
      const double tilt = std::abs(theta);
      const double az = theta >= 0 ? azimuth_rad : azimuth_rad + std::numbers::pi;
      const Support s =
          support(hull, down_direction(tilt, az), model.whole.center_of_mass_mm, hint);
      hint = s.vertex;
      raw[k] = s.value;
    }
    // Facets and pivots make kinks; the smoothed profile keeps their average curvature.
    h_ = raw;
    if (sigma_rad > 0) {
      const int half = static_cast<int>(std::ceil(3 * sigma_rad / step_));
      std::vector<double> w(2 * half + 1);
      double sum = 0;
      for (int i = -half; i <= half; ++i)
        sum += w[i + half] = std::exp(-0.5 * std::pow(i * step_ / sigma_rad, 2));
      for (double& x : w) x /= sum;
      for (int k = 0; k < n_; ++k) {
        double v = 0;
        for (int i = -half; i <= half; ++i) v += w[i + half] * raw[wrap(k + i)];
        h_[k] = v;
      }
    }
    d1_.resize(n_);
    d2_.resize(n_);
    for (int k = 0; k < n_; ++k) {
      d1_[k] = (h_[wrap(k + 1)] - h_[wrap(k - 1)]) / (2 * step_);
      d2_[k] = (h_[wrap(k + 1)] - 2 * h_[k] + h_[wrap(k - 1)]) / (step_ * step_);
    }
  }

  struct Value {
    double h, d1, d2;
  };
  Value at(double theta) const {
    const double u = (theta + std::numbers::pi) / step_;
    const double fl = std::floor(u);
    const double f = u - fl;
    const int k0 = wrap(static_cast<long>(fl)), k1 = wrap(k0 + 1);
    return {h_[k0] + f * (h_[k1] - h_[k0]), d1_[k0] + f * (d1_[k1] - d1_[k0]),
            d2_[k0] + f * (d2_[k1] - d2_[k0])};
  }
  // Nearest local minimum to θ = 0 of the smoothed table (its rest position).
  double rest_near_upright() const {
    int k = wrap(n_ / 2);
    for (int it = 0; it < n_; ++it) {
      const int l = wrap(k - 1), r = wrap(k + 1);
      if (h_[l] < h_[k] && h_[l] <= h_[r])
        k = l;
      else if (h_[r] < h_[k])
        k = r;
      else
        break;
    }
    // Parabolic refinement through the three table points.
    const double hl = h_[wrap(k - 1)], h0 = h_[k], hr = h_[wrap(k + 1)];
    const double den = hl - 2 * h0 + hr;
    const double off = den > 0 ? 0.5 * (hl - hr) / den : 0.0;
    return -std::numbers::pi + (k + std::clamp(off, -0.5, 0.5)) * step_;
  }

 private:
  int wrap(long k) const { return static_cast<int>(((k % n_) + n_) % n_); }
  int n_ = 0;
  double step_ = 0;
  std::vector<double> h_, d1_, d2_;
};

}  // namespace

Rocking simulate_rocking(const ToyModel& model, const ConvexHull& hull, const RockingSettings& s) {
  assert(!hull.empty() && s.step_s > 0 && s.duration_s > 0);
  Rocking out;
  out.azimuth_deg = s.azimuth_deg;
  const double phi = s.azimuth_deg * kDeg;
  const double m = model.whole.mass_g, g = kGravity_mm_s2;
  const Vec3 axis(-std::sin(phi), std::cos(phi), 0.0);  // rotation axis of a tilt towards φ
  const double ic = axis.dot(model.whole.inertia_g_mm2 * axis);
  out.inertia_g_mm2 = ic;
  const Profile p(model, hull, phi, s.profile_step_deg * kDeg, s.smoothing_deg * kDeg);

  auto inertia = [&](const Profile::Value& v) { return ic + m * (v.h * v.h + v.d1 * v.d1); };
  const double rest = p.rest_near_upright();
  out.rest_tilt_deg = rest / kDeg;
  const Profile::Value at_rest = p.at(rest);
  const double j0 = inertia(at_rest);
  const double k0 = m * g * at_rest.d2;
  if (k0 > 0) out.linear_period_s = 2 * std::numbers::pi * std::sqrt(j0 / k0);
  const double c = model.whole.center_of_mass_mm.z();
  const double R = design::righting_height_mm(model.base);
  if (R > c)
    out.formula_period_s = 2 * std::numbers::pi * std::sqrt((ic + m * c * c) / (m * g * (R - c)));
  out.damping_g_mm2_s = 2 * s.damping_ratio * std::sqrt(j0 * std::abs(k0));

  // The push: the kinetic energy that would carry it (undamped) to rest + push_tilt.
  const double lift = std::max(0.0, p.at(rest + s.push_tilt_deg * kDeg).h - at_rest.h);
  out.push_rad_s = std::sqrt(2 * m * g * lift / j0);

  auto accel = [&](double th, double w) {
    const Profile::Value v = p.at(th);
    const double j = inertia(v);
    const double dj = 2 * m * (v.h * v.d1 + v.d1 * v.d2);
    return (-m * g * v.d1 - 0.5 * dj * w * w - out.damping_g_mm2_s * w) / j;
  };
  double th = s.start_tilt_deg ? *s.start_tilt_deg * kDeg : rest, w = out.push_rad_s, t = 0;
  const double start = th;
  const long steps = std::lround(s.duration_s / s.step_s);
  const long every = std::max(1L, std::lround(s.sample_s / s.step_s));
  std::vector<double> crossings;
  double last_outside = 0.0;
  std::vector<double> peaks;  // largest |θ − rest| of each half swing
  double peak = 0.0;
  const double band = s.settle_band_deg * kDeg;
  out.time_s.push_back(0.0);
  out.tilt_deg.push_back(th / kDeg);
  for (long i = 1; i <= steps; ++i) {
    const double h = s.step_s;
    const double k1t = w, k1w = accel(th, w);
    const double k2t = w + 0.5 * h * k1w, k2w = accel(th + 0.5 * h * k1t, w + 0.5 * h * k1w);
    const double k3t = w + 0.5 * h * k2w, k3w = accel(th + 0.5 * h * k2t, w + 0.5 * h * k2w);
    const double k4t = w + h * k3w, k4w = accel(th + h * k3t, w + h * k3w);
    const double prev = th;
    th += h / 6 * (k1t + 2 * k2t + 2 * k3t + k4t);
    w += h / 6 * (k1w + 2 * k2w + 2 * k3w + k4w);
    if (th > std::numbers::pi) th -= 2 * std::numbers::pi;
    if (th < -std::numbers::pi) th += 2 * std::numbers::pi;
    t = i * h;
    // Upward crossings of the rest tilt, interpolated within the step.
    if (prev < rest && th >= rest && std::abs(th - prev) < 1.0)
      crossings.push_back(t - h * (th - rest) / (th - prev));
    if (std::abs(th - rest) > band) last_outside = t;
    if ((prev - rest) * (th - rest) < 0) {
      peaks.push_back(peak);
      peak = 0.0;
    }
    peak = std::max(peak, std::abs(th - rest));
    out.max_tilt_deg = std::max(out.max_tilt_deg, std::abs(th) / kDeg);
    if (i % every == 0) {
      out.time_s.push_back(t);
      out.tilt_deg.push_back(th / kDeg);
    }
  }
  out.final_tilt_deg = th / kDeg;
  out.fell_over = std::abs(th - start) > 10 * kDeg && std::abs(th - rest) > 10 * kDeg;
  if (!out.fell_over && last_outside < t - 1e-9) out.settle_time_s = last_outside;
  // The period from the first few swings (amplitude and so period drift as it decays).
  const std::size_t use = std::min<std::size_t>(crossings.size(), 6);
  if (use >= 2) out.period_s = (crossings[use - 1] - crossings[0]) / static_cast<double>(use - 1);
  // Still swinging at the end: extrapolate the decay of the half swings' amplitudes.
  if (out.settle_time_s < 0 && !out.fell_over && peaks.size() >= 5 && out.period_s > 0) {
    const double first = peaks[1], last = peaks.back();
    const double per_half = std::log(first / last) / static_cast<double>(peaks.size() - 2);
    if (per_half > 1e-6 && last > band) {
      out.settle_time_s = t + std::log(last / band) / per_half * 0.5 * out.period_s;
      out.settle_extrapolated = true;
    }
  }
  return out;
}

}  // namespace rolypoly::analysis
