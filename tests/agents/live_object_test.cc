#include "omniform/agents/live_object.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "agents/test_util.h"
#include "agents/timer_test_objects.h"
#include "omniform/agents/executor.h"
#include "omniform/agents/process.h"
#include "omniform/messages/messages.h"

namespace omniform::agents {
namespace {

using test_objects::BacklogRecorder;
using test_objects::Ticker;

using omniform::testing::Command;
using omniform::testing::WaitFor;
using omniform_msgs::command_t;

// Records the thread every callback runs on.
class ThreadRecorder : public LiveObject {
 public:
  ThreadRecorder(const std::string& name, Bus& bus, Clock& clock) : LiveObject(name, bus, clock) {
    Subscribe<command_t>("A", [this](const command_t&) { Record(); });
    Subscribe<command_t>("B", [this](const command_t&) { Record(); });
    AddTimer(1000, [this] { Record(); });
  }
  ~ThreadRecorder() override { Stop(); }

  void OnStart() override { Record(); }

  std::set<std::thread::id> threads() {
    std::lock_guard lock(mutex_);
    return threads_;
  }
  int calls() {
    std::lock_guard lock(mutex_);
    return calls_;
  }

 private:
  void Record() {
    std::lock_guard lock(mutex_);
    threads_.insert(std::this_thread::get_id());
    ++calls_;
  }
  std::mutex mutex_;
  std::set<std::thread::id> threads_;
  int calls_ = 0;
};

TEST(LiveObject, HandlersRunOnlyOnTheirOwnThread) {
  Bus bus("memq://");
  WallClock clock;
  ThreadRecorder one("one", bus, clock), two("two", bus, clock);
  bus.Start();
  one.Start();
  two.Start();
  std::thread publisher([&] {
    for (int i = 0; i < 2000; ++i) bus.Publish(i % 2 ? "A" : "B", Command(i));
  });
  publisher.join();
  ASSERT_TRUE(WaitFor([&] { return one.calls() > 2000 && two.calls() > 2000; }));
  one.Stop();
  two.Stop();
  EXPECT_EQ(std::set<std::thread::id>{one.thread_id()}, one.threads());
  EXPECT_EQ(std::set<std::thread::id>{two.thread_id()}, two.threads());
  EXPECT_NE(one.thread_id(), two.thread_id());
  EXPECT_NE(one.thread_id(), std::this_thread::get_id());
}

// Two agents bounce a sequence number back and forth.
class Bouncer : public LiveObject {
 public:
  Bouncer(const std::string& name, Bus& bus, Clock& clock, std::string in, std::string out,
          int64_t last)
      : LiveObject(name, bus, clock), out_(std::move(out)), last_(last) {
    Subscribe<command_t>(in, [this](const command_t& c) {
      if (c.seq != expected_) ++out_of_order_;
      expected_ = c.seq + 2;  // the other side has the numbers between
      received_.fetch_add(1);
      if (c.seq < last_) Publish(out_, Command(c.seq + 1));
    });
  }
  ~Bouncer() override { Stop(); }

  void Serve(int64_t first) { Publish(out_, Command(first)); }
  int64_t received() const { return received_.load(); }
  int64_t out_of_order() const { return out_of_order_.load(); }
  void Expect(int64_t first) { expected_ = first; }

 private:
  std::string out_;
  int64_t last_;
  int64_t expected_ = 0;
  std::atomic<int64_t> received_{0};
  std::atomic<int64_t> out_of_order_{0};
};

TEST(LiveObject, PingPong100000MessagesOverMemqLosesNone) {
  constexpr int64_t kMessages = 100000;  // both directions together
  Bus bus("memq://");
  WallClock clock;
  Bouncer ping("ping", bus, clock, "PONG", "PING", kMessages - 1);
  Bouncer pong("pong", bus, clock, "PING", "PONG", kMessages - 1);
  ping.Expect(1);
  pong.Expect(0);
  bus.Start();
  ping.Start();
  pong.Start();
  ping.Serve(0);
  ASSERT_TRUE(WaitFor([&] { return ping.received() + pong.received() == kMessages; }, 240.0))
      << "received " << ping.received() + pong.received();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(kMessages, ping.received() + pong.received());
  EXPECT_EQ(0, ping.out_of_order());
  EXPECT_EQ(0, pong.out_of_order());
  EXPECT_EQ(0u, bus.decode_counters().TotalRejected());
}

// Takes `each` over every message.
class Busy : public LiveObject {
 public:
  Busy(Bus& bus, Clock& clock, std::chrono::milliseconds each = std::chrono::milliseconds(300))
      : LiveObject("busy", bus, clock) {
    Subscribe<command_t>("WORK", [this, each](const command_t&) {
      started_.store(true);
      std::this_thread::sleep_for(each);
      finished_.fetch_add(1);
    });
  }
  ~Busy() override { Stop(); }
  void OnStop() override { stopped_after_ = finished_.load(); }

  std::atomic<bool> started_{false};
  std::atomic<int> finished_{0};
  int stopped_after_ = -1;
};

TEST(LiveObject, StopWhileAHandlerIsBusyLetsItFinishThenRunsNoMore) {
  Bus bus("memq://");
  WallClock clock;
  Busy busy(bus, clock);
  bus.Start();
  busy.Start();
  for (int i = 0; i < 5; ++i) bus.Publish("WORK", Command(i));
  ASSERT_TRUE(WaitFor([&] { return busy.started_.load(); }));
  const auto start = std::chrono::steady_clock::now();
  busy.Stop();
  const auto took = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(1, busy.finished_.load());  // the busy one finished, the 4 queued were dropped
  EXPECT_EQ(1, busy.stopped_after_);    // OnStop ran after it, on the agent's thread
  EXPECT_LT(took, std::chrono::milliseconds(1000));
  EXPECT_FALSE(busy.running());
}

TEST(LiveObject, DrainReturnsOnceWhatWasQueuedIsHandledOnAThreadOrAPool) {
  for (const bool pool : {false, true}) {
    SCOPED_TRACE(pool ? "pool" : "thread");
    Bus bus("memq://");
    WallClock clock;
    Executor executor(2);
    Busy slow(bus, clock, std::chrono::milliseconds(20));
    if (pool) slow.RunOn(&executor);
    bus.Start();
    slow.Start();
    for (int i = 0; i < 10; ++i) bus.Publish("WORK", Command(i));
    ASSERT_TRUE(WaitFor([&] { return slow.finished_.load() > 0; }));
    EXPECT_TRUE(slow.Drain(std::chrono::steady_clock::now() + std::chrono::seconds(5)));
    EXPECT_EQ(10, slow.finished_.load());  // Stop() now would drop none
    slow.Stop();
    EXPECT_FALSE(slow.Drain(std::chrono::steady_clock::now() + std::chrono::seconds(1)));  // stopped
  }
}

TEST(LiveObject, DrainGivesUpAtItsDeadlineAndNeverWaitsForItself) {
  Bus bus("memq://");
  WallClock clock;
  Busy slow(bus, clock, std::chrono::milliseconds(20));
  bus.Start();
  slow.Start();
  for (int i = 0; i < 10; ++i) bus.Publish("WORK", Command(i));
  // 200 ms of work queued, 30 ms allowed.
  EXPECT_FALSE(slow.Drain(std::chrono::steady_clock::now() + std::chrono::milliseconds(30)));
  EXPECT_LT(slow.finished_.load(), 10);
  // From its own thread it would wait for the turn it holds.
  std::atomic<int> from_own{-1};
  slow.Post([&] { from_own = slow.Drain(std::chrono::steady_clock::now() + std::chrono::seconds(5)) ? 1 : 0; });
  ASSERT_TRUE(WaitFor([&] { return from_own.load() >= 0; }));
  EXPECT_EQ(0, from_own.load());
}

class Thrower : public LiveObject {
 public:
  Thrower(Bus& bus, Clock& clock) : LiveObject("thrower", bus, clock) {
    Subscribe<command_t>("R3.CMD", [this](const command_t& c) {
      if (c.seq % 2 == 0) throw std::runtime_error("even sequence " + std::to_string(c.seq));
      handled_.fetch_add(1);
    });
  }
  ~Thrower() override { Stop(); }
  std::atomic<int> handled_{0};
};

TEST(LiveObject, ThrowingHandlerIsReportedWithItsNameAndTheAgentGoesOn) {
  std::mutex mutex;
  std::vector<std::string> reports;
  SetAgentErrorSink([&](const std::string& line) {
    std::lock_guard lock(mutex);
    reports.push_back(line);
  });
  Bus bus("memq://");
  WallClock clock;
  Thrower thrower(bus, clock);
  bus.Start();
  thrower.Start();
  for (int i = 0; i < 10; ++i) bus.Publish("R3.CMD", Command(i));
  ASSERT_TRUE(WaitFor([&] { return thrower.handled_.load() == 5; }));
  thrower.Stop();
  SetAgentErrorSink(nullptr);
  EXPECT_EQ(5u, thrower.handler_errors());
  ASSERT_EQ(5u, reports.size());
  EXPECT_THAT(reports[0], ::testing::HasSubstr("agent 'thrower'"));
  EXPECT_THAT(reports[0], ::testing::HasSubstr("R3.CMD"));
  EXPECT_THAT(reports[0], ::testing::HasSubstr("even sequence 0"));
}

TEST(LiveObject, TimersFollowTheSimulatedClock) {
  test_objects::ExpectTimersFollowTheSimulatedClock(nullptr);
}

// Simulated time orders the events: a message posted at 50 ms is handled
// before the timer due at 75 ms, even when the clock has passed 75 ms while
// the message still waited behind a slow handler; one posted at 100 ms comes
// after the timer. (Without this a loaded machine changed a run: a team
// localizer solved a tick without a detection already in its mailbox.)
TEST(LiveObject, SimulatedTimersWaitForMessagesPostedBeforeThem) {
  test_objects::ExpectMessagesBeforeTheTimerTheyPreceded(nullptr);
}

TEST(LiveObject, TimersFollowTheWallClock) {
  Bus bus("memq://");
  WallClock clock;
  Ticker ticker(bus, clock, 10000);  // 100 Hz
  const int64_t start = clock.NowMicros();
  ticker.Start();
  ASSERT_TRUE(WaitFor([&] { return ticker.count_.load() >= 20; }));
  ticker.Stop();
  const int64_t elapsed = ticker.times_[19] - start;
  // 20 periods of 10 ms: never early; late only by scheduling noise.
  EXPECT_GE(elapsed, 200000);
  EXPECT_LT(elapsed, 2000000);
}

class Quitter : public LiveObject {
 public:
  Quitter(Bus& bus, Clock& clock) : LiveObject("quitter", bus, clock) {}
  ~Quitter() override { Stop(); }
  void OnStart() override { Fatal("camera vanished"); }
};

TEST(LiveObject, FatalAsksTheProcessToExitWithCodeOne) {
  std::vector<std::string> reports;
  SetAgentErrorSink([&](const std::string& line) { reports.push_back(line); });
  Bus bus("memq://");
  WallClock clock;
  Quitter quitter(bus, clock);
  quitter.Start();
  const ExitRequest request = WaitForExit(5.0);
  quitter.Stop();
  SetAgentErrorSink(nullptr);
  EXPECT_EQ(1, request.exit_code);
  EXPECT_EQ("quitter: camera vanished", request.reason);
  ASSERT_EQ(1u, reports.size());
  EXPECT_THAT(reports[0], ::testing::HasSubstr("agent 'quitter' cannot go on: camera vanished"));
}

TEST(LiveObject, PostRunsWorkOnTheObjectsThread) {
  Bus bus("memq://");
  WallClock clock;
  ThreadRecorder recorder("recorder", bus, clock);
  recorder.Start();
  std::atomic<bool> on_own{false};
  ASSERT_TRUE(WaitFor([&] { return recorder.thread_id() != std::thread::id(); }));
  recorder.Post([&] { on_own = std::this_thread::get_id() == recorder.thread_id(); });
  ASSERT_TRUE(WaitFor([&] { return on_own.load(); }));
}

}  // namespace
}  // namespace omniform::agents
