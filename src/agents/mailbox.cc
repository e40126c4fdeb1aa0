#include "omniform/agents/mailbox.h"

#include <algorithm>

namespace omniform::agents {

bool Mailbox::Post(uint64_t source, std::function<void()> run, size_t max_queued,
                   bool* dropped_oldest) {
  const QuietPost result = PostQuietly(source, std::move(run), max_queued, dropped_oldest);
  // A consumer that is busy will find the item without a futex wake-up.
  if (result == QuietPost::kQueuedWaiterAsleep) ready_.notify_one();
  return result != QuietPost::kClosed;
}

void Mailbox::NotifyIfWaiting() {
  bool sleeping = false;
  {
    std::lock_guard lock(mutex_);
    sleeping = waiting_ > 0;
  }
  if (sleeping) ready_.notify_one();
}

Mailbox::QuietPost Mailbox::PostQuietly(uint64_t source, std::function<void()> run,
                                        size_t max_queued, bool* dropped_oldest) {
  bool dropped = false;
  bool sleeping = false;
  {
    std::lock_guard lock(mutex_);
    if (closed_) {
      if (dropped_oldest != nullptr) *dropped_oldest = false;
      return QuietPost::kClosed;
    }
    if (max_queued > 0 && source != 0) {
      size_t& queued = queued_per_source_[source];
      if (queued >= max_queued) {
        const auto oldest = std::find_if(items_.begin(), items_.end(),
                                         [source](const Item& i) { return i.source == source; });
        items_.erase(oldest);
        --queued;
        dropped = true;
      }
      ++queued;
    }
    items_.push_back(Item{source, std::move(run), stamp_ ? stamp_() : 0});
    sleeping = waiting_ > 0;
  }
  if (dropped_oldest != nullptr) *dropped_oldest = dropped;
  return sleeping ? QuietPost::kQueuedWaiterAsleep : QuietPost::kQueued;
}

void Mailbox::StampWith(std::function<int64_t()> now) {
  std::lock_guard lock(mutex_);
  stamp_ = std::move(now);
}

std::optional<int64_t> Mailbox::FrontStamp() const {
  std::lock_guard lock(mutex_);
  if (items_.empty()) return std::nullopt;
  return items_.front().stamp;
}

void Mailbox::Wake() {
  {
    std::lock_guard lock(mutex_);
    woken_ = true;
  }
  ready_.notify_one();
}

Mailbox::WaitResult Mailbox::Wait(Item* item, std::optional<Clock::time_point> deadline) {
  std::unique_lock lock(mutex_);
  const auto ready = [this] { return closed_ || woken_ || !items_.empty(); };
  if (!ready()) {
    ++waiting_;
    bool timed_out = false;
    if (deadline) {
      timed_out = !ready_.wait_until(lock, *deadline, ready);
    } else {
      ready_.wait(lock, ready);
    }
    --waiting_;
    if (timed_out) return WaitResult::kTimeout;
  }
  if (closed_) return WaitResult::kClosed;
  if (!items_.empty()) {
    *item = std::move(items_.front());
    items_.pop_front();
    if (item->source != 0) {
      const auto it = queued_per_source_.find(item->source);
      if (it != queued_per_source_.end() && it->second > 0) --it->second;
    }
    return WaitResult::kItem;
  }
  woken_ = false;
  return WaitResult::kWoken;
}

void Mailbox::Close() {
  std::deque<Item> dropped;
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
    dropped.swap(items_);
    queued_per_source_.clear();
  }
  ready_.notify_all();
  // `dropped` is destroyed here, outside the lock: closures may own messages.
}

size_t Mailbox::size() const {
  std::lock_guard lock(mutex_);
  return items_.size();
}

}  // namespace omniform::agents
