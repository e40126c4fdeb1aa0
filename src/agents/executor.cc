#include "omniform/agents/executor.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>

#include "omniform/agents/live_object.h"

namespace omniform::agents {

namespace {
// The executor whose worker this thread is (nullptr elsewhere).
thread_local const Executor* t_worker_of = nullptr;
}  // namespace

Executor::Executor(int threads) {
  if (threads < 1 || threads > kMaxThreads) {
    throw std::invalid_argument("an executor needs 1.." + std::to_string(kMaxThreads) + " threads, got " +
                                std::to_string(threads));
  }
  workers_.reserve(static_cast<size_t>(threads));
  for (int i = 0; i < threads; ++i) workers_.emplace_back([this] { Work(); });
}

Executor::~Executor() {
  if (attached_.load() != 0) {
    // Our own invariant (STYLE.md "Errors", tier 2): a live object still
    // using the pool would be served by threads that no longer exist.
    std::fprintf(stderr, "omniform: an executor destroyed while %d live objects still run on it\n",
                 attached_.load());
    std::abort();
  }
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  work_.notify_all();
  for (std::thread& worker : workers_) worker.join();
}

int Executor::DefaultThreads() {
  const unsigned cores = std::thread::hardware_concurrency();
  return cores == 0 ? 1 : static_cast<int>(std::min<unsigned>(cores, kMaxThreads));
}

bool Executor::OnWorker() const { return t_worker_of == this; }

void Executor::Schedule(std::function<void()> turn) {
  {
    std::lock_guard lock(mutex_);
    ready_.push_back(std::move(turn));
  }
  work_.notify_one();
}

void Executor::WakeAt(std::weak_ptr<Mailbox> mailbox, Mailbox::Clock::time_point deadline) {
  bool earliest = false;
  {
    std::lock_guard lock(mutex_);
    earliest = wake_ups_.empty() || deadline < wake_ups_.top().deadline;
    wake_ups_.push(WakeUp{deadline, std::move(mailbox)});
  }
  // A worker asleep until a later deadline must look again.
  if (earliest) work_.notify_one();
}

void Executor::FireDueWakeUpsLocked(std::unique_lock<std::mutex>& lock) {
  if (wake_ups_.empty()) return;
  const auto now = Mailbox::Clock::now();
  std::vector<std::weak_ptr<Mailbox>> due;
  while (!wake_ups_.empty() && wake_ups_.top().deadline <= now) {
    due.push_back(wake_ups_.top().mailbox);
    wake_ups_.pop();
  }
  if (due.empty()) return;
  lock.unlock();
  // Wake() schedules a parked object (Schedule takes the lock again).
  for (const auto& weak : due) {
    if (auto mailbox = weak.lock()) mailbox->Wake();
  }
  lock.lock();
}

void Executor::RunFrontLocked(std::unique_lock<std::mutex>& lock) {
  std::function<void()> turn = std::move(ready_.front());
  ready_.pop_front();
  lock.unlock();
  turns_.fetch_add(1, std::memory_order_relaxed);
  try {
    turn();
  } catch (const std::exception& e) {
    // A turn's handlers are guarded (LiveObject::RunGuarded); this is what
    // escaped around them (e.g. an allocation failure).
    ReportAgentError(std::string("executor: a live object's turn threw: ") + e.what());
  } catch (...) {
    ReportAgentError("executor: a live object's turn threw a non-standard exception");
  }
  turn = nullptr;  // what it holds goes outside the lock
  lock.lock();
}

void Executor::Work() {
  t_worker_of = this;
  // Declared before the lock: what is still held is woken after it is
  // released (a woken parked object's Schedule() takes it).
  HeldWakeUps held;
  int turns_held = 0;
  std::unique_lock lock(mutex_);
  for (;;) {
    FireDueWakeUpsLocked(lock);
    if (!ready_.empty()) {
      RunFrontLocked(lock);
      // Threads of their own are woken after kTurnBatch turns at most, and
      // at once when no turn is queued (before this worker may sleep).
      if (!held.empty() && (++turns_held >= kTurnBatch || ready_.empty())) {
        lock.unlock();
        held.Flush();
        lock.lock();
        turns_held = 0;
      }
      continue;
    }
    if (!held.empty()) {
      lock.unlock();
      held.Flush();
      lock.lock();
      turns_held = 0;
      continue;
    }
    if (stopping_) return;
    if (wake_ups_.empty()) {
      work_.wait(lock);
    } else {
      work_.wait_until(lock, wake_ups_.top().deadline);
    }
  }
}

bool Executor::RunOneQueued(std::chrono::microseconds max_wait) {
  std::unique_lock lock(mutex_);
  FireDueWakeUpsLocked(lock);
  if (ready_.empty()) work_.wait_for(lock, max_wait);
  if (ready_.empty()) return false;
  RunFrontLocked(lock);
  return true;
}

}  // namespace omniform::agents
