#include "omniform/agents/clock.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

namespace omniform::agents {
namespace {

TEST(SimulatedClock, MovesOnlyForwardAndWakesListeners) {
  SimulatedClock clock;
  EXPECT_TRUE(clock.IsSimulated());
  EXPECT_EQ(0, clock.NowMicros());
  int wakes = 0;
  const auto id = clock.AddListener([&] { ++wakes; });
  EXPECT_TRUE(clock.Advance(50000));
  EXPECT_FALSE(clock.Advance(50000));
  EXPECT_FALSE(clock.Advance(20000));
  EXPECT_EQ(50000, clock.NowMicros());
  EXPECT_EQ(1, wakes);
  clock.RemoveListener(id);
  clock.Advance(100000);
  EXPECT_EQ(1, wakes);
}

TEST(SimulatedClock, ConcurrentAdvancesKeepTheLatest) {
  SimulatedClock clock;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&clock, t] {
      for (int i = 0; i < 10000; ++i) clock.Advance(int64_t{i} * 4 + t);
    });
  }
  for (auto& thread : threads) thread.join();
  EXPECT_EQ(9999 * 4 + 3, clock.NowMicros());
}

TEST(WallClock, IsMonotonicAndNearTheSystemClock) {
  WallClock clock;
  EXPECT_FALSE(clock.IsSimulated());
  int64_t last = clock.NowMicros();
  for (int i = 0; i < 100000; ++i) {
    const int64_t now = clock.NowMicros();
    ASSERT_GE(now, last);
    last = now;
  }
  const int64_t system = std::chrono::duration_cast<std::chrono::microseconds>(
                             std::chrono::system_clock::now().time_since_epoch())
                             .count();
  EXPECT_NEAR(static_cast<double>(system), static_cast<double>(last), 1e6);
}

}  // namespace
}  // namespace omniform::agents
