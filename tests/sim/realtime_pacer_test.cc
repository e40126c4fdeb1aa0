// The real-time mode's schedule (docs/DESIGN.md "Time"): absolute deadlines,
// lateness that does not add up, overruns counted. On made-up time points.
#include "omniform/sim/realtime_pacer.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace omniform::sim {
namespace {

using std::chrono::milliseconds;
using Time = RealtimePacer::Clock::time_point;

const Time kStart = Time() + std::chrono::hours(1);

TEST(RealtimePacer, DeadlinesAreStartPlusKPeriodsWhateverEachStepTook) {
  RealtimePacer pacer(milliseconds(50));
  pacer.Start(kStart);
  EXPECT_EQ(pacer.NextDeadline(), kStart + milliseconds(50));
  // Each step taken 1..30 ms late (a step's own work, a slow wake-up): the
  // next deadline stays on the grid, so 100 steps end at 5 s, not 5 s plus
  // the sum of the latenesses (1.55 s here).
  for (int k = 1; k <= 100; ++k) {
    ASSERT_EQ(pacer.NextDeadline(), kStart + k * milliseconds(50)) << "step " << k;
    EXPECT_FALSE(pacer.Due(pacer.NextDeadline() - std::chrono::microseconds(1)));
    EXPECT_TRUE(pacer.Due(pacer.NextDeadline()));
    pacer.Stepped(pacer.NextDeadline() + milliseconds(1 + (k % 30)));
  }
  EXPECT_EQ(pacer.NextDeadline(), kStart + 101 * milliseconds(50));
  EXPECT_EQ(pacer.stats().steps, 100);
  EXPECT_EQ(pacer.stats().overruns, 0u);
  EXPECT_EQ(pacer.stats().max_lateness, milliseconds(30));
}

TEST(RealtimePacer, AStepAWholePeriodLateIsAnOverrunAndRestartsTheSchedule) {
  RealtimePacer pacer(milliseconds(50));
  pacer.Start(kStart);
  pacer.Stepped(kStart + milliseconds(50));                  // on time
  pacer.Stepped(kStart + milliseconds(100) + milliseconds(49));  // late, within the period: kept
  EXPECT_EQ(pacer.NextDeadline(), kStart + milliseconds(150));
  EXPECT_EQ(pacer.stats().overruns, 0u);
  // Stopped for 0.32 s: no burst of six catching-up steps, one overrun, and
  // the 0.32 s given up once.
  const Time late = kStart + milliseconds(150) + milliseconds(320);
  pacer.Stepped(late);
  EXPECT_EQ(pacer.stats().overruns, 1u);
  EXPECT_EQ(pacer.stats().dropped_lateness, milliseconds(320));
  EXPECT_EQ(pacer.NextDeadline(), late + milliseconds(50));
  pacer.Stepped(late + milliseconds(50));
  EXPECT_EQ(pacer.NextDeadline(), late + milliseconds(100));
  // Exactly one period late is an overrun too (the step after it would be due at once).
  pacer.Stepped(late + milliseconds(150));
  EXPECT_EQ(pacer.stats().overruns, 2u);
  EXPECT_EQ(pacer.stats().steps, 5);
}

TEST(RealtimePacer, RefusesAPeriodThatIsNotPositive) {
  EXPECT_THROW(RealtimePacer(milliseconds(0)), std::invalid_argument);
}

}  // namespace
}  // namespace omniform::sim
