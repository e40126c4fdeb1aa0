// Executor: a fixed pool of worker threads that runs many live objects
// (M objects on N threads; DESIGN.md "Live objects", `run.threads: pool`).
//
// A live object run on an executor (LiveObject::RunOn) has no thread of its
// own: whenever its mailbox gets work, or one of its wall-clock timers falls
// due, it is queued for a turn, and a free worker runs that turn: its due
// timers and up to kTurnBatch of its queued items, then it parks (nothing
// left) or goes to the back of the queue (more left), so that a busy object
// does not starve the others. An object is queued at most once and run by one
// worker at a time; each turn begins after the previous one ended (the
// mailbox's and the executor's locks order them), so its handlers see what
// its earlier handlers wrote, exactly as on a thread of its own.
//
// The limit: a handler that blocks holds its worker for as long as it
// blocks. The other workers go on serving the other objects, so a pool of N
// stalls only while N handlers block at once, and recovers when they return;
// an object that waits for another object's handler needs a second worker.
// Wall-clock timers fire on the first free worker at or after their deadline,
// late by at most the turn that keeps the workers busy.
//
// A worker holds back the wake-ups its turns' in-process messages give to
// objects with a thread of their own asleep in their mailbox (HeldWakeUps,
// mailbox.h): it wakes them after kTurnBatch turns, or as soon as no turn is
// queued, so that the simulator or a log collector is woken once for many
// messages instead of once for each. What they get, and in which order, is
// unchanged; they see it up to that many turns later. So a handler on a pool
// must not wait for a thread of its own to handle a message it published in
// the same turn (no agent does: they wait for nothing).
//
// Every object run on an executor must be stopped before the executor goes
// (an always-on check aborts otherwise).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <queue>
#include <string>
#include <thread>
#include <vector>

#include "omniform/agents/mailbox.h"

namespace omniform::agents {

class Executor {
 public:
  /// Items a live object handles per turn before the next object's turn.
  static constexpr int kTurnBatch = 16;
  /// The largest pool accepted (config run.pool_threads).
  static constexpr int kMaxThreads = 1024;

  /// Starts `threads` workers. Throws std::invalid_argument unless
  /// 1 <= threads <= kMaxThreads.
  explicit Executor(int threads);
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  /// The default pool size: std::thread::hardware_concurrency(), at least 1.
  static int DefaultThreads();

  int threads() const { return static_cast<int>(workers_.size()); }
  /// Turns run so far (all objects). Thread-safe.
  uint64_t turns() const { return turns_.load(std::memory_order_relaxed); }
  /// True on one of this executor's workers.
  bool OnWorker() const;

  /// Queues `turn` behind the turns already queued. Thread-safe.
  void Schedule(std::function<void()> turn);
  /// Calls `mailbox`->Wake() at `deadline` (if the mailbox still exists),
  /// from a worker. Thread-safe.
  void WakeAt(std::weak_ptr<Mailbox> mailbox, Mailbox::Clock::time_point deadline);

  /// On a worker, while it waits for something another turn must do (a live
  /// object's Stop() waiting for that object's last turn): runs one queued
  /// turn, or waits up to `max_wait` for one. True if it ran one.
  bool RunOneQueued(std::chrono::microseconds max_wait);

  /// Live objects run on this executor and not yet destroyed (LiveObject::RunOn).
  void Attach() { attached_.fetch_add(1); }
  void Detach() { attached_.fetch_sub(1); }

 private:
  struct WakeUp {
    Mailbox::Clock::time_point deadline;
    std::weak_ptr<Mailbox> mailbox;
    bool operator>(const WakeUp& other) const { return deadline > other.deadline; }
  };

  void Work();
  // Wakes the mailboxes whose deadline passed; the lock is held on entry and
  // on return, released while waking.
  void FireDueWakeUpsLocked(std::unique_lock<std::mutex>& lock);
  // Runs one turn; the lock is held on entry and on return, released meanwhile.
  void RunFrontLocked(std::unique_lock<std::mutex>& lock);

  std::mutex mutex_;
  std::condition_variable work_;
  std::deque<std::function<void()>> ready_;
  std::priority_queue<WakeUp, std::vector<WakeUp>, std::greater<WakeUp>> wake_ups_;
  bool stopping_ = false;
  std::vector<std::thread> workers_;
  std::atomic<uint64_t> turns_{0};
  std::atomic<int> attached_{0};
};

}  // namespace omniform::agents
