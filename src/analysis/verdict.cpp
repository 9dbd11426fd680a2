#include "analysis/verdict.h"

#include <cassert>

#include <fmt/core.h>

#include "design/stance.h"

namespace rolypoly::analysis {

Verdict toy_verdict(const design::ToyCheck& check, const ToyAnalysis& analysis,
                    double min_success) {
  assert(min_success >= 0.0 && min_success <= 1.0);
  Verdict v;
  v.min_success = min_success;
  v.success_share = analysis.tolerance.all.probability;
  // The same classification as the printed toy's verdict (design/stance.h), then what only
  // the analysis knows: the tilt curves and the simulated prints.
  const design::Stance stance = design::stance_of(check);
  if (stance == design::Stance::kFalls) {
    v.kind = VerdictKind::kFalls;
    v.headline = std::string("Does not right itself (") + design::to_string(check.balance) + ")";
  } else if (stance == design::Stance::kLeans) {
    v.kind = VerdictKind::kRestsTilted;
    v.headline = fmt::format("Rights itself but leans: rests {:.1f}° off upright", check.lean_deg);
  } else if (!analysis.tilt.upright) {
    v.kind = VerdictKind::kRestsTilted;
    v.headline = fmt::format("Rights itself only in theory: rests tilted {:.1f}°",
                             analysis.tilt.rest_tilt_deg);
  } else if (v.success_share < min_success) {
    v.kind = VerdictKind::kUnreliable;
    v.headline = fmt::format(
        "Rights itself in only {:.1f} % of {} simulated prints (at least {:.0f} % wanted)",
        100 * v.success_share, analysis.tolerance.samples, 100 * min_success);
  } else {
    v.kind = VerdictKind::kRightsItself;
    v.headline = fmt::format("Rights itself ({:.1f} % of {} simulated prints)",
                             100 * v.success_share, analysis.tolerance.samples);
  }
  return v;
}

}  // namespace rolypoly::analysis
