// The live figures: wire utilisation against the baud rate (bits at 10 a byte, 8N1), resend
// requests per minute, and the climbing-rate warning, on a scripted clock.
#include <gtest/gtest.h>

#include "printer/throughput.h"

namespace rolypoly::printer {
namespace {

TEST(ThroughputMeter, UtilisationIsBitsSentOverTheBaudRate) {
  ThroughputMeter m(115200, 0);
  // 11520 bytes a second is 115200 bits: the whole wire.
  for (TimeMs t = 0; t <= 10000; t += 100) m.sample(t, t * 11520 / 1000 / 2, 0);
  EXPECT_NEAR(m.utilisation_pct(10000), 50.0, 1.0);
  EXPECT_NEAR(m.overall_utilisation_pct(10000), 50.0, 1.0);
  // A stall: nothing sent for the last five seconds.
  for (TimeMs t = 10100; t <= 15100; t += 100) m.sample(t, 10000 * 11520 / 1000 / 2, 0);
  EXPECT_NEAR(m.utilisation_pct(15100), 0.0, 1.0);
}

TEST(ThroughputMeter, ResendsPerMinuteCountTheLastMinute) {
  ThroughputMeter m(250000, 0);
  std::int64_t resends = 0;
  for (TimeMs t = 0; t <= 120000; t += 250) {
    if (t % 12000 == 0) ++resends;  // 5 a minute
    m.sample(t, 0, resends);
  }
  EXPECT_NEAR(m.resends_per_min(120000), 5.0, 1.0);
  EXPECT_NEAR(m.overall_resends_per_min(120000), 5.5, 0.6);
  EXPECT_FALSE(m.climb_warning(120000).has_value()) << "a steady low rate is no warning";
}

TEST(ThroughputMeter, WarnsOnceWhenTheResendRateClimbs) {
  ThroughputMeter m(115200, 0);
  std::int64_t resends = 0;
  TimeMs t = 0;
  for (; t <= 6 * 60000; t += 250) {
    if (t % 30000 == 0) ++resends;  // 2 a minute for six minutes
    m.sample(t, 0, resends);
  }
  EXPECT_FALSE(m.climb_warning(t).has_value());
  for (const TimeMs end = t + 60000; t <= end; t += 250) {
    if (t % 2000 == 0) ++resends;  // then 30 a minute: a failing cable
    m.sample(t, 0, resends);
  }
  auto w = m.climb_warning(t);
  ASSERT_TRUE(w.has_value());
  EXPECT_NE(w->find("cable"), std::string::npos) << *w;
  EXPECT_FALSE(m.climb_warning(t + 1000).has_value()) << "not again within five minutes";
}

}  // namespace
}  // namespace rolypoly::printer
