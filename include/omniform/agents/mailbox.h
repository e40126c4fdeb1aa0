// The queue through which a live object receives work: messages posted by the
// Bus's dispatch thread, closures posted by anyone, wake-ups from the clock.
// Mutex + condition variable, as STYLE.md asks; only the owner thread takes.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <unordered_map>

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

  /// Makes a pending or the next Wait() return kWoken (e.g. the simulated
  /// clock moved and timers must be looked at).
  void Wake();

  /// Blocks until an item is queued (returned in *item), Wake() is called,
  /// the deadline passes, or the mailbox is closed. Items still queued when
  /// closed are not returned.
  WaitResult Wait(Item* item, std::optional<Clock::time_point> deadline);

  /// Rejects further posts, drops what is queued and wakes the waiter.
  void Close();

  size_t size() const;

 private:
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<Item> items_;
  std::unordered_map<uint64_t, size_t> queued_per_source_;
  bool woken_ = false;
  bool closed_ = false;
  int waiting_ = 0;  // threads blocked in Wait(): notify only when someone sleeps
  std::function<int64_t()> stamp_;
};

}  // namespace omniform::agents
