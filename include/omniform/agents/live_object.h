// A live object (the paper's §II, after [35]): an agent that owns one
// thread, a mailbox, its subscriptions and its timers.
//
// Every handler, timer callback and posted closure of one object runs on that
// object's own thread, one at a time, so an agent's state needs no locks.
// Run on an Executor (RunOn, executor.h; DESIGN.md "Live objects") the object
// has no thread of its own: its turns run on the pool's workers, one turn at
// a time and each after the previous one, with the same guarantees.
// Messages arrive from the Bus's dispatch thread through the mailbox.
// An exception escaping a handler is reported with the agent's name and what
// it was handling, counted, and the agent goes on; an agent that cannot go on
// calls Fatal(), which stops the process with exit code 1 (process.h).
//
// Lifetime: construct, subscribe and add timers (here or in OnStart()),
// Start(), ..., Stop(). A derived class must call Stop() in its destructor,
// before its own members go. Times are microseconds of the run's Clock.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "omniform/agents/bus.h"
#include "omniform/agents/clock.h"
#include "omniform/agents/executor.h"
#include "omniform/agents/mailbox.h"

namespace omniform::agents {

/// Where handler errors are reported; the default writes one line to stderr.
using ErrorSink = std::function<void(const std::string& line)>;
void SetAgentErrorSink(ErrorSink sink);  // process-wide; nullptr restores the default
void ReportAgentError(const std::string& line);

class LiveObject {
 public:
  using TimerId = uint64_t;

  LiveObject(std::string name, Bus& bus, Clock& clock);
  virtual ~LiveObject();
  LiveObject(const LiveObject&) = delete;
  LiveObject& operator=(const LiveObject&) = delete;

  /// Runs this object's turns on `executor`'s workers instead of a thread of
  /// its own (nullptr: a thread of its own, the default). Call before
  /// Start(); `executor` must outlive this object.
  void RunOn(Executor* executor);

  /// Starts the thread (or queues the first turn on the executor); OnStart()
  /// runs on it before anything else.
  void Start();
  /// Unsubscribes, lets a running handler finish, runs OnStop() on the
  /// object's thread and joins it. Queued messages are dropped. Idempotent.
  /// Called from the object's own thread it only requests the stop; the
  /// owner's Stop() (or the destructor) joins. On an executor it waits for
  /// the object's last turn (OnStop) instead of a join; called from another
  /// object's handler on the same executor it runs queued turns meanwhile,
  /// so that even a pool of one worker gets to that last turn.
  void Stop();
  /// Waits until everything queued in this object's mailbox when it is
  /// called has been handled (a marker posted behind it has run), up to
  /// `deadline` of wall time: the end of a run lets the messages of its
  /// last tick reach their handlers before Stop() drops what is queued.
  /// False on timeout, when the object is not running or is stopping, and
  /// when called from its own thread or from a worker of its executor (it
  /// would wait for a turn it holds up).
  bool Drain(std::chrono::steady_clock::time_point deadline);

  const std::string& name() const { return name_; }
  bool running() const { return running_.load(); }
  /// The object's thread; on an executor, the worker of its latest turn.
  std::thread::id thread_id() const { return thread_id_.load(); }
  /// The executor given to RunOn(), or nullptr.
  Executor* executor() const { return executor_; }
  /// Exceptions that escaped a handler so far.
  uint64_t handler_errors() const { return handler_errors_.load(); }
  /// Timer periods missed because a callback or the clock ran late.
  uint64_t timer_overruns() const { return timer_overruns_.load(); }

  /// Runs `work` on this object's thread. Thread-safe.
  void Post(std::function<void()> work);

 protected:
  /// Subscribes `handler` (run on this object's thread) to `channel`.
  /// Call before Start() or from this object's thread.
  template <typename Message>
  Bus::SubscriptionId Subscribe(const std::string& channel,
                                std::function<void(const Message&)> handler,
                                SubscribeOptions options = {});
  Bus::SubscriptionId SubscribeRaw(const std::string& channel,
                                   std::function<void(const RawMessage&)> handler,
                                   SubscribeOptions options = {});

  template <typename Message>
  bool Publish(const std::string& channel, const Message& message) {
    return bus_.Publish(channel, message);
  }
  /// A message this object will not change any more (in-process: shared, not copied).
  template <typename Message>
  bool Publish(const std::string& channel, std::shared_ptr<const Message> message) {
    return bus_.Publish(channel, std::move(message));
  }

  /// Calls `callback` every `period_us` of the run's clock, first at
  /// `first_due_us` (default: now + period). A callback that runs late does
  /// not fire again for the periods it missed: they are counted as overruns.
  /// Call before Start() or from this object's thread.
  TimerId AddTimer(int64_t period_us, std::function<void()> callback, int64_t first_due_us = -1);
  void CancelTimer(TimerId id);

  /// Reports `reason` and asks the process to exit with code 1.
  void Fatal(const std::string& reason);

  virtual void OnStart() {}
  virtual void OnStop() {}

  Bus& bus() { return bus_; }
  const Bus& bus() const { return bus_; }
  /// Messages and posted work waiting in this object's mailbox. Thread-safe.
  size_t queued() const { return mailbox_->size(); }
  Clock& clock() { return clock_; }
  int64_t NowMicros() const { return clock_.NowMicros(); }
  bool stop_requested() const { return stop_requested_.load(); }

 private:
  struct Timer {
    int64_t period_us = 0;
    int64_t due_us = 0;
    std::function<void()> callback;
  };

  void Run();
  // One turn on the executor: OnStart the first time, due timers and up to
  // Executor::kTurnBatch items; then parks, goes to the back of the queue,
  // or (stopped) runs OnStop and lets Stop() return.
  void RunTurn();
  void ScheduleTurn();
  // Before parking: asks the executor to wake the mailbox when the earliest
  // wall-clock timer falls due (once per deadline).
  void ArmWallDeadline();
  void RunTimers();
  // Simulated clock: hands the earliest timer's due time to the mailbox,
  // whose clock listener wakes the object only once the clock reaches it.
  void PublishNextDue();
  // Simulated clock: false when a timer fell due since the last RunTimers
  // (the clock moved before the listener saw the due time): run them again
  // rather than wait.
  bool ParkableAfterTimers() const;
  void RunGuarded(const char* what, const std::function<void()>& work);
  std::optional<Mailbox::Clock::time_point> NextWallDeadline() const;

  std::string name_;
  Bus& bus_;
  Clock& clock_;
  std::shared_ptr<Mailbox> mailbox_ = std::make_shared<Mailbox>();
  std::vector<Bus::SubscriptionId> subscriptions_;
  std::map<TimerId, Timer> timers_;
  // Simulated clock: the earliest due_us of timers_ (INT64_MAX: none), as
  // last handed to the mailbox (Mailbox::SetTimerDue) for the clock listener.
  int64_t next_simulated_due_ = INT64_MAX;
  TimerId next_timer_id_ = 1;
  SimulatedClock::ListenerId clock_listener_ = 0;
  std::thread thread_;
  std::atomic<std::thread::id> thread_id_{};
  // On an executor: the worker running a turn now (none between turns), so
  // that Stop() knows when it is called from the object's own handler.
  Executor* executor_ = nullptr;
  std::atomic<std::thread::id> turn_thread_{};
  std::atomic<bool> started_{false};
  bool on_start_done_ = false;  // turns only
  int64_t armed_due_us_ = INT64_MIN;                 // turns only: the deadline handed to WakeAt
  Mailbox::Clock::time_point armed_at_{};            // turns only: ... and when it fires
  std::mutex finished_mutex_;
  std::condition_variable finished_changed_;
  bool finished_ = false;  // the last turn ran OnStop
  std::atomic<bool> running_{false};
  std::atomic<bool> stop_requested_{false};
  std::atomic<uint64_t> handler_errors_{0};
  std::atomic<uint64_t> timer_overruns_{0};
};

template <typename Message>
Bus::SubscriptionId LiveObject::Subscribe(const std::string& channel,
                                          std::function<void(const Message&)> handler,
                                          SubscribeOptions options) {
  // The channel name goes with the handler so that an error report can say
  // what was being handled.
  auto guarded = [this, channel, handler = std::move(handler)](const Message& message) {
    RunGuarded(channel.c_str(), [&] { handler(message); });
  };
  subscriptions_.push_back(
      bus_.Subscribe<Message>(channel, mailbox_, std::move(guarded), options));
  return subscriptions_.back();
}

}  // namespace omniform::agents
