// The queue through which a live object receives work: messages posted by the
// Bus's dispatch thread, closures posted by anyone, wake-ups from the clock.
// Mutex + condition variable, as STYLE.md asks; only the owner thread takes.
// Served by an executor (ServeBy, DESIGN.md "Live objects") the owner does not
// block in Wait(): it takes what is there, then parks, and the first post or
// wake-up after that calls the executor back to give it a turn.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <unordered_map>
#include <vector>

namespace omniform::agents {

class Mailbox {
 public:
  using Clock = std::chrono::steady_clock;

  struct Item {
    uint64_t source = 0;  // subscription id, 0 for plain posts
    std::function<void()> run;
    int64_t stamp = 0;    // the stamp clock's time when posted (0 without one)
  };

  /// Stamps every item with `now()` as it is posted (the owner's simulated
  /// clock), so that the owner can order its timers against its messages.
  /// Call before anything is posted.
  void StampWith(std::function<int64_t()> now);
  /// The stamp of the item Wait() would return next, if any.
  std::optional<int64_t> FrontStamp() const;

  enum class WaitResult { kItem, kWoken, kTimeout, kClosed };

  /// Queues `run`. With `max_queued` > 0, at most that many items of `source`
  /// stay queued: the oldest of them is dropped (and true stored in
  /// `*dropped_oldest`). Returns false, queuing nothing, once closed.
  bool Post(uint64_t source, std::function<void()> run, size_t max_queued = 0,
            bool* dropped_oldest = nullptr);

  enum class QuietPost { kQueued, kQueuedWaiterAsleep, kClosed };
  /// As Post(), but leaves the waiter asleep; after kQueuedWaiterAsleep,
  /// NotifyIfWaiting() must follow. The Bus posts a burst of messages this
  /// way and wakes each consumer once: one futex wake-up per burst instead
  /// of one per message, which on a virtual machine costs more than the
  /// delivery itself.
  QuietPost PostQuietly(uint64_t source, std::function<void()> run, size_t max_queued,
                        bool* dropped_oldest);
  void NotifyIfWaiting();
  /// As Post(), but an owner asleep in Wait() is left asleep (then
  /// kQueuedWaiterAsleep: NotifyIfWaiting() must follow); a parked owner
  /// (ServeBy) is queued for its turn at once, as by Post(). For
  /// HeldWakeUps.
  QuietPost PostHoldingWaiter(uint64_t source, std::function<void()> run, size_t max_queued,
                              bool* dropped_oldest);

  /// Makes a pending or the next Wait() return kWoken (e.g. the simulated
  /// clock moved and timers must be looked at).
  void Wake();
  /// Simulated timers: the earliest due time of the owner's timers
  /// (INT64_MAX: none), set by the owner. WakeIfDue(now) is Wake() when
  /// `now` has reached it, else nothing: a clock advance that makes no timer
  /// due costs the owner no turn. An owner that sets the due time and then
  /// reads the clock sees every advance whose WakeIfDue found the old one
  /// (both take the lock).
  void SetTimerDue(int64_t due_us);
  void WakeIfDue(int64_t now_us);

  /// Blocks until an item is queued (returned in *item), Wake() is called,
  /// the deadline passes, or the mailbox is closed. Items still queued when
  /// closed are not returned.
  WaitResult Wait(Item* item, std::optional<Clock::time_point> deadline);

  /// Rejects further posts, drops what is queued and wakes the waiter (or
  /// calls back a parked owner's executor, so that it can run OnStop).
  void Close();

  // ---- served by an executor instead of a waiting thread

  /// From now on the owner takes with Take() and Park() instead of Wait(),
  /// and `ready` is called (on the posting, waking or closing thread, outside
  /// the lock) once each time work comes for a parked owner. Call once,
  /// before the owner's first turn; the owner starts unparked.
  void ServeBy(std::function<void()> ready);
  /// As Wait() with its deadline passed: never blocks; kTimeout when there is
  /// nothing to take and no wake-up pending.
  WaitResult Take(Item* item);
  /// Ends the owner's turn if there is nothing to do: true (parked) when no
  /// item, wake-up or close is pending, and the next one calls `ready`; false
  /// when one came meanwhile (the owner goes on taking). After true the
  /// owner must not touch itself any more: another thread may already run it.
  bool Park();

  size_t size() const;
  /// Threads blocked in Wait() now (0 or 1: only the owner waits).
  int waiting() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<Item> items_;
  std::unordered_map<uint64_t, size_t> queued_per_source_;
  bool woken_ = false;
  int64_t timer_due_ = INT64_MAX;  // SetTimerDue()
  bool closed_ = false;
  int waiting_ = 0;  // threads blocked in Wait(): notify only when someone sleeps
  std::function<int64_t()> stamp_;
  std::function<void()> ready_callback_;  // ServeBy(): the executor's hook
  bool parked_ = false;                   // ServeBy(): the owner's turn ended idle

  // Post() and PostQuietly(): with `claimed`, un-parks a parked owner (and
  // says so) instead of leaving it for NotifyIfWaiting().
  QuietPost PostLocked(uint64_t source, std::function<void()> run, size_t max_queued, bool* dropped_oldest,
                       bool* claimed);
  // The shared part of Wait() and Take(); the lock is held.
  WaitResult TakeLocked(Item* item);
  // ServeBy(): un-parks a parked owner; true if the caller must call `ready`.
  bool ClaimParkedLocked();

};

/// The wake-ups a thread holds back: while one is open on a thread
/// (OnThisThread()), the Bus's in-process deliveries from that thread to an
/// owner asleep in Mailbox::Wait() queue the message and leave the owner
/// asleep until Flush() (or the end of this object), which wakes each such
/// owner once. An executor's worker holds them across a few turns
/// (Executor::kTurnBatch at most, and never while it waits for work): a
/// thread of its own that handles messages faster than the pool publishes
/// them (the simulator taking 1 000 robots' commands of a tick, a log
/// collector) is then woken once for a batch of them instead of once for
/// each, as the Bus's dispatch thread wakes a consumer once a burst (a
/// futex wake-up and a context switch each, which on a virtual machine
/// cost more than the delivery). What is queued, and in which order, is
/// the same; only when its owner looks is later. A parked owner (served by
/// an executor) is queued for its turn at once. Opened on the thread that
/// uses it; an inner one holds until its own end.
class HeldWakeUps {
 public:
  HeldWakeUps();
  ~HeldWakeUps();
  HeldWakeUps(const HeldWakeUps&) = delete;
  HeldWakeUps& operator=(const HeldWakeUps&) = delete;

  /// The one open on this thread, or nullptr.
  static HeldWakeUps* OnThisThread();
  /// Remembers `mailbox` (once) to wake at Flush().
  void Hold(std::shared_ptr<Mailbox> mailbox);
  bool empty() const { return held_.empty(); }
  /// Wakes every owner held back (NotifyIfWaiting) and forgets them. Call
  /// without holding locks that a parked owner's executor takes.
  void Flush();

 private:
  std::vector<std::shared_ptr<Mailbox>> held_;
  HeldWakeUps* previous_ = nullptr;
};

}  // namespace omniform::agents
