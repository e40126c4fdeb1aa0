#include "omniform/bridge/command_watchdog.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace omniform::bridge {
namespace {

using Event = CommandWatchdog::Event;
using State = CommandWatchdog::State;

TEST(CommandWatchdog, HoldsTheTruckStoppedUntilTheFirstCommand) {
  CommandWatchdog watchdog(250000);
  EXPECT_TRUE(watchdog.stopped());
  EXPECT_EQ(watchdog.Check(10'000'000), Event::kNone);  // waiting is not an expiry
  EXPECT_EQ(watchdog.expirations(), 0u);
  EXPECT_EQ(watchdog.Feed(10'000'000), Event::kNone);
  EXPECT_FALSE(watchdog.stopped());
}

TEST(CommandWatchdog, ExpiresExactlyAtTheTimeoutAndOnce) {
  CommandWatchdog watchdog(250000);
  watchdog.Feed(1'000'000);
  EXPECT_EQ(watchdog.Check(1'249'999), Event::kNone);
  EXPECT_FALSE(watchdog.stopped());
  EXPECT_EQ(watchdog.Check(1'250'000), Event::kExpired);
  EXPECT_TRUE(watchdog.stopped());
  EXPECT_EQ(watchdog.state(), State::kExpired);
  EXPECT_EQ(watchdog.Check(1'300'000), Event::kNone);  // said once
  EXPECT_EQ(watchdog.Check(9'000'000), Event::kNone);
  EXPECT_EQ(watchdog.expirations(), 1u);
}

TEST(CommandWatchdog, EveryFreshCommandPostponesTheDeadline) {
  CommandWatchdog watchdog(250000);
  for (int64_t t = 0; t <= 2'000'000; t += 50000) {  // 20 Hz commands
    watchdog.Feed(t);
    EXPECT_EQ(watchdog.Check(t + 49999), Event::kNone);
  }
  EXPECT_EQ(watchdog.expirations(), 0u);
}

TEST(CommandWatchdog, ResumesOnTheNextFreshCommand) {
  CommandWatchdog watchdog(250000);
  watchdog.Feed(0);
  ASSERT_EQ(watchdog.Check(300000), Event::kExpired);
  EXPECT_EQ(watchdog.Feed(400000), Event::kResumed);
  EXPECT_FALSE(watchdog.stopped());
  EXPECT_EQ(watchdog.Check(649999), Event::kNone);
  EXPECT_EQ(watchdog.Check(650000), Event::kExpired);
  EXPECT_EQ(watchdog.expirations(), 2u);
}

TEST(CommandWatchdog, RefusesANonPositiveTimeout) {
  EXPECT_THROW(CommandWatchdog(0), std::invalid_argument);
}

}  // namespace
}  // namespace omniform::bridge
