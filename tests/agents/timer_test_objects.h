// Live objects the live-object and executor tests share: a ticker, and a
// recorder of the order in which messages and a simulated timer are handled.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "agents/test_util.h"
#include "omniform/agents/executor.h"
#include "omniform/agents/live_object.h"
#include "omniform/messages/messages.h"

namespace omniform::agents::test_objects {

/// Notes the time of every firing of a timer of `period_us`.
class Ticker : public LiveObject {
 public:
  Ticker(Bus& bus, Clock& clock, int64_t period_us) : LiveObject("ticker", bus, clock) {
    AddTimer(period_us, [this] {
      times_.push_back(NowMicros());
      count_.fetch_add(1);
    });
  }
  ~Ticker() override { Stop(); }
  std::vector<int64_t> times_;  // read only after Stop()
  std::atomic<int> count_{0};
};

/// Handles, in order, the messages on "A" (the first one slowly, so that a
/// backlog builds up) and a timer due at 75 ms of simulated time; says what
/// it did, in order.
class BacklogRecorder : public LiveObject {
 public:
  BacklogRecorder(Bus& bus, Clock& clock) : LiveObject("backlog", bus, clock) {
    Subscribe<omniform_msgs::command_t>("A", [this](const omniform_msgs::command_t& c) {
      if (c.seq == 1) {
        started_.store(true);
        std::this_thread::sleep_for(std::chrono::milliseconds(150));
      }
      Note("message " + std::to_string(c.seq));
    });
    AddTimer(75000, [this] { Note("timer"); }, 75000);
  }
  ~BacklogRecorder() override { Stop(); }
  std::vector<std::string> events() {
    std::lock_guard lock(mutex_);
    return events_;
  }
  std::atomic<bool> started_{false};

 private:
  void Note(const std::string& what) {
    std::lock_guard lock(mutex_);
    events_.push_back(what);
  }
  std::mutex mutex_;
  std::vector<std::string> events_;
};

/// A 20 Hz timer on a simulated clock fires once per period the clock
/// passes, at the period's time, and a jump of three periods fires once (two
/// overruns). On `executor` when given.
inline void ExpectTimersFollowTheSimulatedClock(Executor* executor) {
  using omniform::testing::WaitFor;
  Bus bus("memq://");
  SimulatedClock clock;
  Ticker ticker(bus, clock, 50000);  // 20 Hz, the control period
  if (executor != nullptr) ticker.RunOn(executor);
  ticker.Start();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(0, ticker.count_.load());  // simulated time has not moved
  for (int k = 1; k <= 10; ++k) {
    clock.Advance(k * 50000);
    ASSERT_TRUE(WaitFor([&] { return ticker.count_.load() == k; })) << k;
  }
  clock.Advance(10 * 50000 + 3 * 50000);  // a jump of three periods fires once
  ASSERT_TRUE(WaitFor([&] { return ticker.count_.load() == 11; }));
  ticker.Stop();
  EXPECT_EQ(2u, ticker.timer_overruns());
  ASSERT_EQ(11u, ticker.times_.size());
  for (int k = 1; k <= 10; ++k) EXPECT_EQ(k * 50000, ticker.times_[static_cast<size_t>(k - 1)]);
}

/// Simulated time orders the events: a message posted at 50 ms is handled
/// before the timer due at 75 ms, even when the clock has passed 75 ms while
/// the message still waited behind a slow handler; one posted at 100 ms
/// comes after the timer. Direct and through LCM; on `executor` when given.
inline void ExpectMessagesBeforeTheTimerTheyPreceded(Executor* executor) {
  using omniform::testing::Command;
  using omniform::testing::WaitFor;
  for (const bool direct : {true, false}) {
    Bus bus("memq://", BusOptions{direct});
    SimulatedClock clock;
    bus.DriveClock(&clock);
    BacklogRecorder recorder(bus, clock);
    if (executor != nullptr) recorder.RunOn(executor);
    bus.Start();
    recorder.Start();
    omniform_msgs::sim_clock_t tick{};
    tick.utime = 50000;
    bus.Publish(messages::kSimClockChannel, tick);
    ASSERT_TRUE(WaitFor([&] { return clock.NowMicros() == 50000; }));
    bus.Publish("A", Command(1));
    ASSERT_TRUE(WaitFor([&] { return recorder.started_.load(); }));
    bus.Publish("A", Command(2));  // waits behind message 1, stamped 50 ms
    tick.utime = 100000;
    bus.Publish(messages::kSimClockChannel, tick);
    ASSERT_TRUE(WaitFor([&] { return clock.NowMicros() == 100000; }));
    bus.Publish("A", Command(3));  // stamped 100 ms
    ASSERT_TRUE(WaitFor([&] { return recorder.events().size() == 4; })) << direct;
    EXPECT_EQ((std::vector<std::string>{"message 1", "message 2", "timer", "message 3"}), recorder.events())
        << (direct ? "direct" : "through LCM");
    recorder.Stop();
    bus.Stop();
  }
}

}  // namespace omniform::agents::test_objects
