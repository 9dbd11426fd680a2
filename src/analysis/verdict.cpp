#include "analysis/verdict.h"

#include <cassert>

#include <fmt/core.h>

namespace rolypoly::analysis {

Verdict toy_verdict(const design::ToyCheck& check, const ToyAnalysis& analysis,
                    double min_success) {
  assert(min_success >= 0.0 && min_success <= 1.0);
  Verdict v;
  v.min_success = min_success;
  v.success_share = analysis.tolerance.all.probability;
  if (!check.rights_itself()) {
    v.kind = VerdictKind::kFalls;
    v.headline = std::string("Does not right itself (") + design::to_string(check.balance) + ")";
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
