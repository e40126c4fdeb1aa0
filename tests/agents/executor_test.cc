// Live objects on an executor (agents/executor.h; DESIGN.md "Live objects"):
// many objects on a few workers, each object's turns one at a time and in
// order, timers on the wall and the simulated clock, stopping, fairness.
#include "omniform/agents/executor.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "agents/test_util.h"
#include "agents/timer_test_objects.h"
#include "omniform/agents/live_object.h"
#include "omniform/messages/messages.h"

namespace omniform::agents {
namespace {

using test_objects::BacklogRecorder;
using test_objects::Ticker;

using omniform::testing::Command;
using omniform::testing::WaitFor;
using omniform_msgs::command_t;

// Spins for about `us` microseconds (a handler that does some work, long
// enough for another worker to run into it if it could).
void Spin(int us) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(us);
  while (std::chrono::steady_clock::now() < until) {
  }
}

// Counts its calls, notes when two of them overlapped (an atomic raised on
// entry, lowered on exit) and whether its messages came in order. The state
// outside the atomics is the object's own, read only after Stop(): that is
// what a pool must keep race-free without locks in the agent.
class Probe : public LiveObject {
 public:
  Probe(const std::string& name, Bus& bus, Clock& clock, const std::string& channel, int spin_us = 0,
        int64_t timer_period_us = 0)
      : LiveObject(name, bus, clock), spin_us_(spin_us) {
    Subscribe<command_t>(channel, [this](const command_t& c) {
      Enter();
      if (c.seq != next_seq_) ++out_of_order_;
      next_seq_ = c.seq + 1;
      ++messages_;
      Leave();
      handled_.fetch_add(1);
    });
    if (timer_period_us > 0) {
      AddTimer(timer_period_us, [this] {
        Enter();
        timer_times_.push_back(NowMicros());
        ticks_.fetch_add(1);
        Leave();
      });
    }
  }
  ~Probe() override { Stop(); }

  void OnStart() override {
    Enter();
    on_start_thread_ = std::this_thread::get_id();
    Leave();
    handled_.fetch_add(1);
  }
  void OnStop() override {
    Enter();
    ++on_stop_calls_;
    on_stop_thread_ = std::this_thread::get_id();
    Leave();
  }
  /// Work posted from outside, in the object's turns like a handler.
  void PostWork() {
    Post([this] {
      Enter();
      ++posted_;
      Leave();
      handled_.fetch_add(1);
    });
  }

  int overlaps() const { return overlaps_.load(); }
  /// OnStart, messages and posted work handled so far (not timer calls).
  int handled() const { return handled_.load(); }
  int ticks() const { return ticks_.load(); }
  // After Stop():
  int messages() const { return messages_; }
  int out_of_order() const { return out_of_order_; }
  int posted() const { return posted_; }
  int on_stop_calls() const { return on_stop_calls_; }
  std::thread::id on_start_thread() const { return on_start_thread_; }
  std::thread::id on_stop_thread() const { return on_stop_thread_; }
  const std::set<std::thread::id>& threads() const { return threads_; }
  const std::vector<int64_t>& timer_times() const { return timer_times_; }

 private:
  void Enter() {
    if (inside_.fetch_add(1) != 0) overlaps_.fetch_add(1);
    threads_.insert(std::this_thread::get_id());
    if (spin_us_ > 0) Spin(spin_us_);
  }
  void Leave() { inside_.fetch_sub(1); }

  const int spin_us_;
  std::atomic<int> inside_{0};
  std::atomic<int> overlaps_{0};
  std::atomic<int> handled_{0};
  std::atomic<int> ticks_{0};
  int64_t next_seq_ = 0;
  int messages_ = 0;
  int out_of_order_ = 0;
  int posted_ = 0;
  int on_stop_calls_ = 0;
  std::thread::id on_start_thread_;
  std::thread::id on_stop_thread_;
  std::set<std::thread::id> threads_;
  std::vector<int64_t> timer_times_;
};

TEST(Executor, RejectsAPoolOfNoOrTooManyThreads) {
  EXPECT_THAT([] { Executor executor(0); }, ::testing::ThrowsMessage<std::invalid_argument>(
                                                ::testing::HasSubstr("an executor needs 1..1024 threads, got 0")));
  EXPECT_THROW(Executor(-3), std::invalid_argument);
  EXPECT_THROW(Executor(Executor::kMaxThreads + 1), std::invalid_argument);
  EXPECT_GE(Executor::DefaultThreads(), 1);
}

// Eight objects on two workers, messages from four publishing threads, posts
// from the test's: every object's handlers ran on the pool's two threads,
// never two at once, its messages in order, none lost.
TEST(Executor, RunsManyObjectsOnFewerThreadsEachOneAtATimeAndInOrder) {
  constexpr int kObjects = 8;
  constexpr int kMessages = 400;  // per object
  Executor executor(2);
  Bus bus("memq://");
  WallClock clock;
  std::vector<std::unique_ptr<Probe>> probes;
  for (int i = 0; i < kObjects; ++i) {
    probes.push_back(std::make_unique<Probe>("probe" + std::to_string(i), bus, clock, "P" + std::to_string(i),
                                             /*spin_us=*/20, /*timer_period_us=*/2000));
    probes.back()->RunOn(&executor);
  }
  bus.Start();
  for (auto& probe : probes) probe->Start();
  // Each object's channel has one publisher (per-channel order is what the
  // bus promises); the four publishers race each other onto the pool.
  std::vector<std::thread> publishers;
  for (int p = 0; p < 4; ++p) {
    publishers.emplace_back([&bus, p] {
      for (int seq = 0; seq < kMessages; ++seq) {
        for (int i = p; i < kObjects; i += 4) bus.Publish("P" + std::to_string(i), Command(seq));
      }
    });
  }
  for (int k = 0; k < 50; ++k) {
    for (auto& probe : probes) probe->PostWork();
  }
  for (std::thread& publisher : publishers) publisher.join();
  ASSERT_TRUE(WaitFor([&] {
    for (auto& probe : probes) {
      if (probe->handled() < kMessages + 50 + 1) return false;
    }
    return true;
  }, 60.0));
  for (auto& probe : probes) probe->Stop();
  std::set<std::thread::id> all_threads;
  for (auto& probe : probes) {
    SCOPED_TRACE(probe->name());
    EXPECT_EQ(0, probe->overlaps());
    EXPECT_EQ(kMessages, probe->messages());
    EXPECT_EQ(0, probe->out_of_order());
    EXPECT_EQ(50, probe->posted());
    EXPECT_EQ(1, probe->on_stop_calls());
    all_threads.insert(probe->threads().begin(), probe->threads().end());
  }
  EXPECT_LE(all_threads.size(), 2u) << "eight objects, two workers";
  EXPECT_EQ(0u, all_threads.count(std::this_thread::get_id()));
  EXPECT_GT(executor.turns(), 0u);
}

TEST(Executor, WallClockTimersFireOnTime) {
  Executor executor(2);
  Bus bus("memq://");
  WallClock clock;
  Ticker ticker(bus, clock, 10000);  // 100 Hz
  ticker.RunOn(&executor);
  const int64_t start = clock.NowMicros();
  ticker.Start();
  ASSERT_TRUE(WaitFor([&] { return ticker.count_.load() >= 20; }));
  ticker.Stop();
  const int64_t elapsed = ticker.times_[19] - start;
  // 20 periods of 10 ms: never early; late only by scheduling noise.
  EXPECT_GE(elapsed, 200000);
  EXPECT_LT(elapsed, 2000000);
  for (size_t k = 0; k < ticker.times_.size(); ++k) {
    EXPECT_GE(ticker.times_[k] - start, static_cast<int64_t>(k + 1) * 10000) << "firing " << k << " came early";
  }
}

TEST(Executor, SimulatedClockTimersFireOncePerAdvance) {
  Executor executor(1);
  test_objects::ExpectTimersFollowTheSimulatedClock(&executor);
}

// An advance of the simulated clock wakes only the objects it makes a timer
// due for: an object without a timer costs no turn per advance (a team of
// 1 000 robots has thousands), and one whose timer is due every tenth
// advance gets a turn for that one, fired at its time, however the advances
// race with its turns (this thread advances while the pool serves).
TEST(Executor, ClockAdvancesTurnOnlyTheObjectsWithATimerDue) {
  using omniform::testing::WaitFor;
  Executor executor(2);
  Bus bus("memq://");
  SimulatedClock clock;
  class Idle : public LiveObject {
   public:
    Idle(Bus& b, Clock& c) : LiveObject("idle", b, c) {}
    ~Idle() override { Stop(); }
  };
  Idle idle(bus, clock);
  Ticker ticker(bus, clock, 10 * 1000);
  idle.RunOn(&executor);
  ticker.RunOn(&executor);
  idle.Start();
  ticker.Start();
  ASSERT_TRUE(WaitFor([&] { return executor.turns() >= 2; }));  // the first turns (OnStart)
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const uint64_t before = executor.turns();
  constexpr int kAdvances = 2000;  // 1 ms each: the ticker is due at every tenth
  for (int k = 1; k <= kAdvances; ++k) {
    clock.Advance(k * 1000);
    if (k % 10 == 0) {
      ASSERT_TRUE(WaitFor([&] { return ticker.count_.load() == k / 10; })) << k;
    }
  }
  // No lower bound on the turns: a turn still under way when the clock
  // makes its timer due runs it without a new one (LiveObject::RunTurn looks
  // at the timers again before it parks), and the firings are checked below.
  const uint64_t turns = executor.turns() - before;
  ticker.Stop();
  EXPECT_LE(turns, static_cast<uint64_t>(kAdvances / 10 + 5)) << "turns for advances that made nothing due";
  ASSERT_EQ(static_cast<size_t>(kAdvances / 10), ticker.times_.size());
  for (size_t k = 0; k < ticker.times_.size(); ++k) EXPECT_EQ(static_cast<int64_t>(k + 1) * 10000, ticker.times_[k]);
  EXPECT_EQ(0u, ticker.timer_overruns());
}

// The ordering rule of RunTimers (a simulated timer due at D waits for the
// messages stamped before D) on a pool of one worker, through LCM and direct.
TEST(Executor, SimulatedTimersWaitForMessagesPostedBeforeThem) {
  Executor executor(1);
  test_objects::ExpectMessagesBeforeTheTimerTheyPreceded(&executor);
}

class Busy : public LiveObject {
 public:
  Busy(Bus& bus, Clock& clock) : LiveObject("busy", bus, clock) {
    Subscribe<command_t>("WORK", [this](const command_t&) {
      started_.store(true);
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      finished_.fetch_add(1);
    });
  }
  ~Busy() override { Stop(); }
  void OnStop() override {
    stopped_after_ = finished_.load();
    on_stop_thread_ = std::this_thread::get_id();
  }

  std::atomic<bool> started_{false};
  std::atomic<int> finished_{0};
  int stopped_after_ = -1;
  std::thread::id on_stop_thread_;
};

TEST(Executor, StopWhileAHandlerIsBusyLetsItFinishThenRunsNoMore) {
  Executor executor(2);
  Bus bus("memq://");
  WallClock clock;
  Busy busy(bus, clock);
  busy.RunOn(&executor);
  bus.Start();
  busy.Start();
  for (int i = 0; i < 5; ++i) bus.Publish("WORK", Command(i));
  ASSERT_TRUE(WaitFor([&] { return busy.started_.load(); }));
  const auto start = std::chrono::steady_clock::now();
  busy.Stop();
  const auto took = std::chrono::steady_clock::now() - start;
  EXPECT_EQ(1, busy.finished_.load());  // the busy one finished, the 4 queued were dropped
  EXPECT_EQ(1, busy.stopped_after_);    // OnStop ran after it, on a worker
  EXPECT_NE(std::this_thread::get_id(), busy.on_stop_thread_);
  EXPECT_NE(std::thread::id(), busy.on_stop_thread_);
  EXPECT_LT(took, std::chrono::milliseconds(1000));
  EXPECT_FALSE(busy.running());
  // Stopped, it takes no more work (and Stop is idempotent).
  bus.Publish("WORK", Command(9));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(1, busy.finished_.load());
  busy.Stop();
}

// Stops itself from its third message.
class SelfStopper : public LiveObject {
 public:
  SelfStopper(Bus& bus, Clock& clock) : LiveObject("self_stopper", bus, clock) {
    Subscribe<command_t>("QUIT", [this](const command_t& c) {
      ++handled_;
      if (c.seq == 2) {
        Stop();  // only asks: the turn ends after this handler
        stop_returned_.store(true);
      }
    });
  }
  ~SelfStopper() override { Stop(); }
  void OnStop() override { ++on_stop_calls_; }
  std::atomic<bool> stop_returned_{false};
  int handled_ = 0;        // after Stop()
  int on_stop_calls_ = 0;  // after Stop()
};

TEST(Executor, AnObjectStoppingItselfEndsItsTurnsAndLeavesThePoolServing) {
  Executor executor(1);  // one worker: a self-stop that waited for itself would hang it
  Bus bus("memq://");
  WallClock clock;
  SelfStopper quitter(bus, clock);
  Probe other("other", bus, clock, "OTHER");
  quitter.RunOn(&executor);
  other.RunOn(&executor);
  bus.Start();
  quitter.Start();
  other.Start();
  for (int i = 0; i < 6; ++i) bus.Publish("QUIT", Command(i));
  ASSERT_TRUE(WaitFor([&] { return quitter.stop_returned_.load(); }));
  for (int i = 0; i < 10; ++i) bus.Publish("OTHER", Command(i));
  ASSERT_TRUE(WaitFor([&] { return other.handled() == 11; }));  // OnStart + 10 messages
  quitter.Stop();  // the owner's Stop returns: the last turn already ran
  other.Stop();
  EXPECT_EQ(3, quitter.handled_);  // messages 0, 1, 2; the rest were dropped
  EXPECT_EQ(1, quitter.on_stop_calls_);
  EXPECT_FALSE(quitter.running());
  EXPECT_EQ(10, other.messages());
  EXPECT_EQ(0, other.out_of_order());
}

// Stops another object of the same one-worker pool from its handler, while
// that object's turn is queued behind this one.
class OtherStopper : public LiveObject {
 public:
  OtherStopper(Bus& bus, Clock& clock, LiveObject* victim) : LiveObject("other_stopper", bus, clock), victim_(victim) {
    Subscribe<command_t>("STOP_IT", [this](const command_t&) {
      victim_->Stop();
      stopped_it_.store(true);
    });
  }
  ~OtherStopper() override { Stop(); }
  std::atomic<bool> stopped_it_{false};

 private:
  LiveObject* victim_;
};

TEST(Executor, StoppingAnotherObjectFromAHandlerDoesNotHangAOneWorkerPool) {
  Executor executor(1);
  Bus bus("memq://");
  WallClock clock;
  Probe victim("victim", bus, clock, "V", /*spin_us=*/0, /*timer_period_us=*/1000);
  OtherStopper stopper(bus, clock, &victim);
  victim.RunOn(&executor);
  stopper.RunOn(&executor);
  bus.Start();
  victim.Start();
  stopper.Start();
  ASSERT_TRUE(WaitFor([&] { return victim.ticks() >= 3; }));
  bus.Publish("V", Command(0));
  bus.Publish("STOP_IT", Command(0));
  ASSERT_TRUE(WaitFor([&] { return stopper.stopped_it_.load(); }, 10.0)) << "the pool's one worker hung";
  stopper.Stop();
  EXPECT_FALSE(victim.running());
  EXPECT_EQ(1, victim.on_stop_calls());
  EXPECT_EQ(0, victim.overlaps());
}

// Fairness: an object with a long backlog hands the worker on after
// kTurnBatch items; one message for another object is not left behind all.
TEST(Executor, ABusyObjectDoesNotStarveTheOthers) {
  constexpr int kBacklog = 2000;
  Executor executor(1);
  Bus bus("memq://");
  WallClock clock;
  Probe busy("busy", bus, clock, "BUSY", /*spin_us=*/20);
  std::atomic<int> busy_when_served{-1};
  class Single : public LiveObject {
   public:
    Single(Bus& bus, Clock& clock, Probe* busy, std::atomic<int>* seen) : LiveObject("single", bus, clock) {
      Subscribe<command_t>("ONE", [busy, seen](const command_t&) { seen->store(busy->handled()); });
    }
    ~Single() override { Stop(); }
  } single(bus, clock, &busy, &busy_when_served);
  // Holds the one worker until both objects' first turns are queued, busy's first.
  std::atomic<bool> open{false};
  class Gate : public LiveObject {
   public:
    Gate(Bus& bus, Clock& clock, std::atomic<bool>* open) : LiveObject("gate", bus, clock), open_(open) {}
    ~Gate() override { Stop(); }
    void OnStart() override {
      while (!open_->load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }

   private:
    std::atomic<bool>* open_;
  } gate(bus, clock, &open);
  gate.RunOn(&executor);
  busy.RunOn(&executor);
  single.RunOn(&executor);
  bus.Start();
  // Everything is queued before either starts: both mailboxes full, one worker.
  for (int i = 0; i < kBacklog; ++i) bus.Publish("BUSY", Command(i));
  bus.Publish("ONE", Command(0));
  gate.Start();
  busy.Start();
  single.Start();
  open.store(true);
  ASSERT_TRUE(WaitFor([&] { return busy.handled() == kBacklog + 1; }, 60.0));
  single.Stop();
  busy.Stop();
  gate.Stop();
  // The busy object's first turn is OnStart + kTurnBatch messages, then the
  // other's turn comes; without the batch limit it would come after all 2000.
  EXPECT_EQ(Executor::kTurnBatch + 1, busy_when_served.load());
  EXPECT_LT(busy_when_served.load(), kBacklog / 10);
  EXPECT_EQ(kBacklog, busy.messages());
  EXPECT_EQ(0, busy.out_of_order());
}

// The documented limit: a handler that blocks holds one worker; the others
// go on serving everybody else, and the blocked object resumes when released.
TEST(Executor, ABlockingHandlerHoldsOneWorkerAndTheRestGoOn) {
  Executor executor(2);
  Bus bus("memq://");
  WallClock clock;
  std::atomic<bool> release{false};
  std::atomic<int> blocked_done{0};
  class Blocker : public LiveObject {
   public:
    Blocker(Bus& bus, Clock& clock, std::atomic<bool>* release, std::atomic<int>* done)
        : LiveObject("blocker", bus, clock) {
      Subscribe<command_t>("BLOCK", [release, done](const command_t&) {
        while (!release->load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        done->fetch_add(1);
      });
    }
    ~Blocker() override { Stop(); }
  } blocker(bus, clock, &release, &blocked_done);
  Probe a("a", bus, clock, "A", 0, 2000), b("b", bus, clock, "B");
  blocker.RunOn(&executor);
  a.RunOn(&executor);
  b.RunOn(&executor);
  bus.Start();
  blocker.Start();
  a.Start();
  b.Start();
  bus.Publish("BLOCK", Command(0));
  bus.Publish("BLOCK", Command(1));
  for (int i = 0; i < 100; ++i) {
    bus.Publish("A", Command(i));
    bus.Publish("B", Command(i));
  }
  const int ticks_before = a.ticks();
  ASSERT_TRUE(WaitFor([&] { return a.handled() >= 101 && b.handled() == 101 && a.ticks() >= ticks_before + 5; }))
      << "one blocked handler stalled a pool of two";
  EXPECT_EQ(0, blocked_done.load());
  release.store(true);
  ASSERT_TRUE(WaitFor([&] { return blocked_done.load() == 2; }));
  blocker.Stop();
  a.Stop();
  b.Stop();
  EXPECT_EQ(100, a.messages());
  EXPECT_EQ(100, b.messages());
}

// A pool's turns hold back the wake-ups of a thread of its own that their
// messages would give (HeldWakeUps, DESIGN.md "Live objects"): a consumer
// asleep in Mailbox::Wait() is not woken by each message published in a
// turn, only once the turns end, and then gets every one of them, in order.
// (Woken by each, it would take the first while the turn still runs.)
TEST(Executor, MessagesOfATurnWakeAThreadOfItsOwnOnceTheTurnEnds) {
  Bus bus("memq://");
  WallClock clock;
  auto mailbox = std::make_shared<Mailbox>();
  std::atomic<int> handled{0};
  std::vector<int64_t> sequence;  // the consumer's own, read after it is joined
  bus.Subscribe<command_t>("R2.CMD", mailbox, [&](const command_t& c) {
    sequence.push_back(c.seq);
    handled.fetch_add(1);
  });
  bus.Start();
  std::thread consumer([&] {
    Mailbox::Item item;
    while (mailbox->Wait(&item, std::nullopt) != Mailbox::WaitResult::kClosed) {
      if (item.run) item.run();
      item = Mailbox::Item{};
    }
  });
  // Asleep (waiting counts under the mailbox's lock, before the wait).
  ASSERT_TRUE(WaitFor([&] { return mailbox->waiting() == 1; }));
  Executor executor(1);
  std::atomic<int> handled_during_turn{-1};
  {
    Probe producer("producer", bus, clock, "UNUSED");
    producer.RunOn(&executor);
    producer.Start();
    producer.Post([&] {
      for (int64_t seq = 1; seq <= 3; ++seq) {
        bus.Publish("R2.CMD", Command(seq));
        // Time for a woken consumer to take it.
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      handled_during_turn.store(handled.load());
    });
    ASSERT_TRUE(WaitFor([&] { return handled.load() == 3; }));
    producer.Stop();
  }
  EXPECT_EQ(0, handled_during_turn.load());
  mailbox->Close();
  consumer.join();
  bus.Stop();
  EXPECT_THAT(sequence, ::testing::ElementsAre(1, 2, 3));
}

// Two hundred objects (a team of forty robots' agents) on two workers, each
// with a wall timer and its own stream of messages.
TEST(Executor, TwoHundredObjectsOnTwoWorkers) {
  constexpr int kObjects = 200;
  constexpr int kMessages = 50;
  Executor executor(2);
  Bus bus("memq://");
  WallClock clock;
  std::vector<std::unique_ptr<Probe>> probes;
  for (int i = 0; i < kObjects; ++i) {
    probes.push_back(std::make_unique<Probe>("probe" + std::to_string(i), bus, clock, "Q" + std::to_string(i),
                                             /*spin_us=*/0, /*timer_period_us=*/5000));
    probes.back()->RunOn(&executor);
  }
  bus.Start();
  for (auto& probe : probes) probe->Start();
  std::thread publisher([&] {
    for (int seq = 0; seq < kMessages; ++seq) {
      for (int i = 0; i < kObjects; ++i) bus.Publish("Q" + std::to_string(i), Command(seq));
    }
  });
  publisher.join();
  ASSERT_TRUE(WaitFor([&] {
    for (auto& probe : probes) {
      if (probe->handled() < kMessages + 1 || probe->ticks() < 3) return false;
    }
    return true;
  }, 60.0));
  // Stopped in another order than started, from the test's thread.
  for (int i = kObjects - 1; i >= 0; i -= 2) probes[static_cast<size_t>(i)]->Stop();
  for (int i = 0; i < kObjects; i += 2) probes[static_cast<size_t>(i)]->Stop();
  std::set<std::thread::id> all_threads;
  for (auto& probe : probes) {
    SCOPED_TRACE(probe->name());
    EXPECT_EQ(0, probe->overlaps());
    EXPECT_EQ(kMessages, probe->messages());
    EXPECT_EQ(0, probe->out_of_order());
    EXPECT_EQ(1, probe->on_stop_calls());
    EXPECT_FALSE(probe->running());
    all_threads.insert(probe->threads().begin(), probe->threads().end());
  }
  EXPECT_LE(all_threads.size(), 2u);
}

// Objects that are never started, or stopped before their first turn, leave
// a pool that can go (no object still attached, no turn left behind).
TEST(Executor, ObjectsNeverStartedOrStoppedAtOnceDoNotHoldThePool) {
  Executor executor(1);
  Bus bus("memq://");
  WallClock clock;
  {
    Probe never("never", bus, clock, "N");
    never.RunOn(&executor);
  }
  Probe at_once("at_once", bus, clock, "N", 0, 1000);
  at_once.RunOn(&executor);
  at_once.Start();
  at_once.Stop();
  EXPECT_EQ(1, at_once.on_stop_calls());
  EXPECT_FALSE(at_once.running());
}

}  // namespace
}  // namespace omniform::agents
