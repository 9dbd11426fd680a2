#include "analysis/verdict.h"

#include <gtest/gtest.h>

#include "design/stance.h"

namespace rolypoly::analysis {
namespace {

// A balanced toy that rests upright and survives the simulated prints.
struct Case {
  design::ToyCheck check;
  ToyAnalysis analysis;
  Case() {
    check.balance = design::Balance::kRightsItself;
    check.lean_deg = 0.2;
    analysis.tilt.upright = true;
    analysis.tolerance.all.probability = 0.99;
    analysis.tolerance.samples = 1000;
  }
};

TEST(Verdict, ABalancedUprightRobustToyRightsItself) {
  const Case c;
  const Verdict v = toy_verdict(c.check, c.analysis, 0.95);
  EXPECT_TRUE(v.ok());
  EXPECT_EQ(v.kind, VerdictKind::kRightsItself);
  EXPECT_NE(v.headline.find("99.0 %"), std::string::npos) << v.headline;
}

// The design's verdict and the printed toy's (design/stance.h) classify alike: a toy that
// leans more than the allowed 1.5° at rest is not "rights itself" in either.
TEST(Verdict, ALeanBeyondTheAllowedIsRestingTiltedAsThePrintedVerdictSays) {
  Case c;
  c.check.lean_deg = 2.4;
  const Verdict v = toy_verdict(c.check, c.analysis, 0.95);
  EXPECT_EQ(design::stance_of(c.check), design::Stance::kLeans);
  EXPECT_EQ(v.kind, VerdictKind::kRestsTilted);
  EXPECT_FALSE(v.ok());
  EXPECT_NE(v.headline.find("leans"), std::string::npos) << v.headline;
  EXPECT_NE(v.headline.find("2.4°"), std::string::npos) << v.headline;
}

TEST(Verdict, FallsAndUnreliableAreNotOk) {
  Case falls;
  falls.check.balance = design::Balance::kFalls;
  EXPECT_EQ(toy_verdict(falls.check, falls.analysis, 0.95).kind, VerdictKind::kFalls);
  EXPECT_EQ(design::stance_of(falls.check), design::Stance::kFalls);

  Case tilted;
  tilted.analysis.tilt.upright = false;
  tilted.analysis.tilt.rest_tilt_deg = 12.0;
  EXPECT_EQ(toy_verdict(tilted.check, tilted.analysis, 0.95).kind, VerdictKind::kRestsTilted);

  Case shaky;
  shaky.analysis.tolerance.all.probability = 0.183;
  const Verdict v = toy_verdict(shaky.check, shaky.analysis, 0.95);
  EXPECT_EQ(v.kind, VerdictKind::kUnreliable);
  EXPECT_NE(v.headline.find("18.3 %"), std::string::npos) << v.headline;
}

}  // namespace
}  // namespace rolypoly::analysis
