#pragma once
// One verdict for a designed toy, so that the summary, the report's heading and colour and
// the exit code always agree (README "Exit codes"): it rights itself only when its centre of
// mass is below the righting point, it rests upright, and at least `min_success` of
// simulated prints (the tolerance Monte-Carlo) right themselves.

#include <string>

#include "analysis/toy_analysis.h"
#include "design/toy_check.h"

namespace rolypoly::analysis {

enum class VerdictKind {
  kRightsItself,
  kFalls,        // c_M at or above 1/(2a): the balance check fails
  kRestsTilted,  // balanced in theory, but it comes to rest leaning
  kUnreliable,   // fewer than min_success of printed toys would right themselves
};

struct Verdict {
  VerdictKind kind = VerdictKind::kFalls;
  std::string headline;  // "Rights itself", "Rights itself in only 18.3 % of printed toys", ...
  double success_share = 0.0;  // of the simulated prints, 0..1
  double min_success = 0.95;
  bool ok() const { return kind == VerdictKind::kRightsItself; }
};

// Precondition: 0 ≤ min_success ≤ 1.
Verdict toy_verdict(const design::ToyCheck& check, const ToyAnalysis& analysis, double min_success);

}  // namespace rolypoly::analysis
