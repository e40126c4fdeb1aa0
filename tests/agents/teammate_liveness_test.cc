// Which teammates are alive, from heartbeats on wall time (docs/DESIGN.md "Live objects").
#include "omniform/agents/teammate_liveness.h"

#include <gtest/gtest.h>

namespace omniform::agents {
namespace {

constexpr int64_t kSecond = 1000000;

TEST(TeammateLiveness, LostAfterTheSilenceAndAliveWhenHeardAgain) {
  TeammateLiveness liveness({kSecond, true});
  liveness.Start(0);
  liveness.Heard(2, 100000);
  EXPECT_FALSE(liveness.Lost(2, 1100000));  // silent for exactly 1 s: not yet
  EXPECT_TRUE(liveness.Lost(2, 1100001));
  EXPECT_EQ("R2 lost: no heartbeat for 1.0 s", liveness.Describe(2, 1100001));
  liveness.Heard(2, 1200000);
  EXPECT_FALSE(liveness.Lost(2, 1300000));
  EXPECT_EQ("R2 alive: no heartbeat for 0.1 s", liveness.Describe(2, 1300000));
}

TEST(TeammateLiveness, NeverHeardCountsFromStartOnlyWhenAskedTo) {
  TeammateLiveness follower({kSecond, true});
  follower.Start(5 * kSecond);
  EXPECT_FALSE(follower.Lost(3, 5 * kSecond + kSecond / 2));
  EXPECT_TRUE(follower.Lost(3, 6 * kSecond + 1));
  TeammateLiveness simulator({kSecond, false});
  simulator.Start(0);
  EXPECT_FALSE(simulator.Lost(3, 100 * kSecond));  // a node not up yet is not lost
  EXPECT_EQ("R3 never heard", simulator.Describe(3, 100 * kSecond));
  EXPECT_FALSE(simulator.SilentFor(3, 100 * kSecond).has_value());
}

TEST(TeammateLiveness, AStoppingProcessIsLostAtOnce) {
  TeammateLiveness liveness({kSecond, false});
  liveness.Heard(2, 0, /*stopping=*/true);
  EXPECT_TRUE(liveness.Lost(2, 1));
  EXPECT_EQ("R2 lost: its process is stopping", liveness.Describe(2, 1));
  liveness.Heard(2, 10, false);  // restarted
  EXPECT_FALSE(liveness.Lost(2, 20));
}

TEST(TeammateLiveness, AnOutOfOrderStampDoesNotRewindTheLastHeard) {
  TeammateLiveness liveness({kSecond, false});
  liveness.Heard(2, 2 * kSecond);
  liveness.Heard(2, kSecond);  // a late delivery
  EXPECT_FALSE(liveness.Lost(2, 2 * kSecond + kSecond / 2));
}

}  // namespace
}  // namespace omniform::agents
