#include "omniform/agents/live_object.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdio>
#include <exception>
#include <future>
#include <memory>
#include <mutex>

#include "omniform/agents/process.h"

namespace omniform::agents {

namespace {
std::mutex g_sink_mutex;
ErrorSink g_sink;
}  // namespace

void SetAgentErrorSink(ErrorSink sink) {
  std::lock_guard lock(g_sink_mutex);
  g_sink = std::move(sink);
}

void ReportAgentError(const std::string& line) {
  std::lock_guard lock(g_sink_mutex);
  if (g_sink) {
    g_sink(line);
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
}

LiveObject::LiveObject(std::string name, Bus& bus, Clock& clock)
    : name_(std::move(name)), bus_(bus), clock_(clock) {
  if (clock_.IsSimulated()) {
    // Simulated time: a message posted before a timer fell due is handled
    // before the timer fires (RunTimers), whatever this thread's backlog.
    mailbox_->StampWith([&clock] { return clock.NowMicros(); });
  }
}

LiveObject::~LiveObject() {
  Stop();
  if (executor_ != nullptr) executor_->Detach();
}

void LiveObject::RunOn(Executor* executor) {
  if (started_.load() || executor == executor_) return;  // before Start() only
  if (executor_ != nullptr) executor_->Detach();
  executor_ = executor;
  if (executor_ != nullptr) executor_->Attach();
}

void LiveObject::Start() {
  if (started_.load() || stop_requested_.load()) return;  // an object starts once
  started_.store(true);
  if (auto* simulated = dynamic_cast<SimulatedClock*>(&clock_)) {
    // Simulated time moves only on SIM.CLOCK: wake the loop to look at
    // timers, when one is due (an object without one due has nothing to do
    // at an advance: 1 000 robots' agents woken for nothing cost a turn
    // each a tick). ParkableAfterTimers() catches an advance that found the
    // previous due time.
    std::weak_ptr<Mailbox> mailbox = mailbox_;
    clock_listener_ = simulated->AddListener([mailbox, simulated] {
      if (auto m = mailbox.lock()) m->WakeIfDue(simulated->NowMicros());
    });
  }
  running_.store(true);
  if (executor_ != nullptr) {
    // Work for a parked object queues its next turn; the first turn runs
    // OnStart() and takes whatever was posted before it.
    mailbox_->ServeBy([this] { ScheduleTurn(); });
    ScheduleTurn();
    return;
  }
  thread_ = std::thread([this] { Run(); });
}

void LiveObject::Stop() {
  stop_requested_.store(true);
  for (Bus::SubscriptionId id : subscriptions_) bus_.Unsubscribe(id);
  subscriptions_.clear();
  if (clock_listener_ != 0) {
    static_cast<SimulatedClock&>(clock_).RemoveListener(clock_listener_);
    clock_listener_ = 0;
  }
  mailbox_->Close();
  if (executor_ != nullptr) {
    if (!started_.load()) return;
    // Our own handler asked to stop: the turn ends after it returns, and
    // the owner's Stop() from another thread waits for that.
    if (turn_thread_.load() == std::this_thread::get_id()) return;
    std::unique_lock lock(finished_mutex_);
    if (executor_->OnWorker()) {
      // Another object's handler on this pool: the last turn may be queued
      // behind us, so run queued turns while waiting (a pool of one worker
      // would wait for ever otherwise).
      while (!finished_) {
        lock.unlock();
        executor_->RunOneQueued(std::chrono::milliseconds(1));
        lock.lock();
      }
    } else {
      finished_changed_.wait(lock, [this] { return finished_; });
    }
    running_.store(false);
    return;
  }
  if (thread_.joinable()) {
    if (thread_.get_id() == std::this_thread::get_id()) {
      // Our own handler asked to stop: the loop ends after it returns, and
      // the owner's Stop() from another thread joins it.
      return;
    }
    thread_.join();
  }
  running_.store(false);
}

bool LiveObject::Drain(std::chrono::steady_clock::time_point deadline) {
  if (!running_.load() || stop_requested_.load()) return false;
  const std::thread::id me = std::this_thread::get_id();
  if (thread_id_.load() == me || turn_thread_.load() == me) return false;
  if (executor_ != nullptr && executor_->OnWorker()) return false;
  // FIFO: the marker runs after every item queued before it.
  auto handled = std::make_shared<std::promise<void>>();
  std::future<void> done = handled->get_future();
  if (!mailbox_->Post(0, [handled] { handled->set_value(); })) return false;
  return done.wait_until(deadline) == std::future_status::ready;
}

void LiveObject::Post(std::function<void()> work) {
  mailbox_->Post(0, [this, work = std::move(work)] { RunGuarded("posted work", work); });
}

Bus::SubscriptionId LiveObject::SubscribeRaw(const std::string& channel,
                                             std::function<void(const RawMessage&)> handler,
                                             SubscribeOptions options) {
  auto guarded = [this, channel, handler = std::move(handler)](const RawMessage& message) {
    RunGuarded(channel.c_str(), [&] { handler(message); });
  };
  subscriptions_.push_back(bus_.SubscribeRaw(channel, mailbox_, std::move(guarded), options));
  return subscriptions_.back();
}

LiveObject::TimerId LiveObject::AddTimer(int64_t period_us, std::function<void()> callback,
                                         int64_t first_due_us) {
  if (period_us <= 0) period_us = 1;
  const TimerId id = next_timer_id_++;
  const int64_t due = first_due_us >= 0 ? first_due_us : clock_.NowMicros() + period_us;
  timers_.emplace(id, Timer{period_us, due, std::move(callback)});
  PublishNextDue();
  mailbox_->Wake();
  return id;
}

void LiveObject::CancelTimer(TimerId id) {
  timers_.erase(id);
  PublishNextDue();
}

void LiveObject::PublishNextDue() {
  if (!clock_.IsSimulated()) return;
  int64_t next = INT64_MAX;
  for (const auto& [id, timer] : timers_) next = std::min(next, timer.due_us);
  if (next == next_simulated_due_) return;
  next_simulated_due_ = next;
  mailbox_->SetTimerDue(next);
}

bool LiveObject::ParkableAfterTimers() const {
  // Without timers nothing can fall due (timers are added on this thread).
  if (!clock_.IsSimulated() || timers_.empty()) return true;
  // The clock may have moved past the due time set by RunTimers while the
  // listener still saw the previous one: then look at the timers again.
  return clock_.NowMicros() < next_simulated_due_;
}

void LiveObject::Fatal(const std::string& reason) {
  ReportAgentError("agent '" + name_ + "' cannot go on: " + reason);
  RequestExit(1, name_ + ": " + reason);
}

void LiveObject::RunGuarded(const char* what, const std::function<void()>& work) {
  try {
    work();
  } catch (const std::exception& e) {
    handler_errors_.fetch_add(1);
    ReportAgentError("agent '" + name_ + "': handler for " + what + " threw: " + e.what());
  } catch (...) {
    handler_errors_.fetch_add(1);
    ReportAgentError("agent '" + name_ + "': handler for " + what + " threw a non-standard exception");
  }
}

void LiveObject::RunTimers() {
  if (timers_.empty()) return;
  int64_t now = clock_.NowMicros();
  if (clock_.IsSimulated()) {
    // None due even at the clock's time: none due at an earlier one either
    // (the mailbox's lock is not taken for nothing, once per message).
    if (next_simulated_due_ > now) return;
    // Events in the order of simulated time: a timer due at D waits for the
    // messages posted before D (stamped < D) that are still queued; those
    // posted at D or later come after it. Without this, a thread that fell
    // behind would fire a timer before messages that came first (a team
    // localizer solving a tick without a detection already in its mailbox),
    // and a run would depend on the machine's load.
    if (const std::optional<int64_t> next = mailbox_->FrontStamp()) now = std::min(now, *next);
  }
  std::vector<TimerId> due;
  for (const auto& [id, timer] : timers_) {
    if (timer.due_us <= now) due.push_back(id);
  }
  for (TimerId id : due) {
    auto it = timers_.find(id);
    if (it == timers_.end()) continue;  // cancelled by an earlier callback
    Timer& timer = it->second;
    const int64_t missed = (now - timer.due_us) / timer.period_us;
    if (missed > 0) timer_overruns_.fetch_add(static_cast<uint64_t>(missed));
    timer.due_us += (missed + 1) * timer.period_us;
    const std::function<void()> callback = timer.callback;  // the callback may cancel itself
    RunGuarded("timer", callback);
    if (stop_requested_.load()) break;
  }
  if (!due.empty()) PublishNextDue();
}

std::optional<Mailbox::Clock::time_point> LiveObject::NextWallDeadline() const {
  if (timers_.empty() || clock_.IsSimulated()) return std::nullopt;
  int64_t next = INT64_MAX;
  for (const auto& [id, timer] : timers_) next = std::min(next, timer.due_us);
  const int64_t wait_us = std::max<int64_t>(0, next - clock_.NowMicros());
  return Mailbox::Clock::now() + std::chrono::microseconds(wait_us);
}

void LiveObject::Run() {
  thread_id_.store(std::this_thread::get_id());
  RunGuarded("OnStart", [this] { OnStart(); });
  while (!stop_requested_.load()) {
    RunTimers();
    if (stop_requested_.load()) break;
    // A timer due and nothing queued that must come first: to the timers.
    if (!ParkableAfterTimers() && mailbox_->size() == 0) continue;
    Mailbox::Item item;
    const Mailbox::WaitResult result = mailbox_->Wait(&item, NextWallDeadline());
    if (result == Mailbox::WaitResult::kClosed) break;
    if (result == Mailbox::WaitResult::kItem) item.run();
  }
  RunGuarded("OnStop", [this] { OnStop(); });
}

void LiveObject::ScheduleTurn() {
  executor_->Schedule([this] { RunTurn(); });
}

void LiveObject::ArmWallDeadline() {
  if (timers_.empty() || clock_.IsSimulated()) return;
  int64_t next = INT64_MAX;
  for (const auto& [id, timer] : timers_) next = std::min(next, timer.due_us);
  const auto now = Mailbox::Clock::now();
  // Armed already and not fired yet: the wake-up on its way is the one needed.
  if (next == armed_due_us_ && armed_at_ > now) return;
  armed_due_us_ = next;
  armed_at_ = now + std::chrono::microseconds(std::max<int64_t>(0, next - clock_.NowMicros()));
  executor_->WakeAt(mailbox_, armed_at_);
}

void LiveObject::RunTurn() {
  // Everything here runs as Run() does on a thread of its own, cut into turns
  // where Run() would block in Mailbox::Wait().
  const std::thread::id self = std::this_thread::get_id();
  turn_thread_.store(self);
  thread_id_.store(self);
  if (!on_start_done_) {
    on_start_done_ = true;
    RunGuarded("OnStart", [this] { OnStart(); });
  }
  int handled = 0;
  while (!stop_requested_.load()) {
    RunTimers();
    if (stop_requested_.load()) break;
    Mailbox::Item item;
    const Mailbox::WaitResult result = mailbox_->Take(&item);
    if (result == Mailbox::WaitResult::kClosed) break;
    if (result == Mailbox::WaitResult::kItem) {
      item.run();
      item = Mailbox::Item{};  // the message goes now, not after the next turn
      if (++handled >= Executor::kTurnBatch) {
        // Fairness: the others' turns first, then ours again.
        turn_thread_.store(std::thread::id());
        ScheduleTurn();
        return;
      }
      continue;
    }
    if (result == Mailbox::WaitResult::kWoken) continue;
    if (!ParkableAfterTimers()) continue;
    // Nothing to do: park until a post, a wake-up or the next wall deadline.
    ArmWallDeadline();
    turn_thread_.store(std::thread::id());
    if (mailbox_->Park()) return;  // from here on another worker may run us
    turn_thread_.store(self);
  }
  RunGuarded("OnStop", [this] { OnStop(); });
  turn_thread_.store(std::thread::id());
  // Notified under the lock: the moment Stop() sees finished_ it may destroy us.
  std::lock_guard lock(finished_mutex_);
  finished_ = true;
  finished_changed_.notify_all();
}

}  // namespace omniform::agents
