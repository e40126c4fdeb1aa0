#include "omniform/agents/mailbox.h"

#include <algorithm>
#include <limits>

namespace omniform::agents {

bool Mailbox::Post(uint64_t source, std::function<void()> run, size_t max_queued,
                   bool* dropped_oldest) {
  bool claimed = false;
  const QuietPost result = PostLocked(source, std::move(run), max_queued, dropped_oldest, &claimed);
  if (claimed) {
    ready_callback_();  // set once before any claim can happen, never changed after
  } else if (result == QuietPost::kQueuedWaiterAsleep) {
    // A consumer that is busy will find the item without a futex wake-up.
    ready_.notify_one();
  }
  return result != QuietPost::kClosed;
}

void Mailbox::NotifyIfWaiting() {
  bool sleeping = false;
  bool claimed = false;
  {
    std::lock_guard lock(mutex_);
    sleeping = waiting_ > 0;
    claimed = ClaimParkedLocked();
  }
  if (claimed) ready_callback_();
  if (sleeping) ready_.notify_one();
}

Mailbox::QuietPost Mailbox::PostQuietly(uint64_t source, std::function<void()> run,
                                        size_t max_queued, bool* dropped_oldest) {
  return PostLocked(source, std::move(run), max_queued, dropped_oldest, nullptr);
}

Mailbox::QuietPost Mailbox::PostHoldingWaiter(uint64_t source, std::function<void()> run, size_t max_queued,
                                             bool* dropped_oldest) {
  bool claimed = false;
  const QuietPost result = PostLocked(source, std::move(run), max_queued, dropped_oldest, &claimed);
  if (claimed) {
    ready_callback_();
    return QuietPost::kQueued;
  }
  return result;
}

Mailbox::QuietPost Mailbox::PostLocked(uint64_t source, std::function<void()> run, size_t max_queued,
                                       bool* dropped_oldest, bool* claimed) {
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
    // A parked owner counts as asleep: a quiet post leaves it parked until
    // NotifyIfWaiting(), a loud one (claimed != nullptr) un-parks it now.
    sleeping = waiting_ > 0 || parked_;
    if (claimed != nullptr) *claimed = ClaimParkedLocked();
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

// No time is before the end of time: due whatever the owner set.
void Mailbox::Wake() { WakeIfDue(std::numeric_limits<int64_t>::max()); }

void Mailbox::SetTimerDue(int64_t due_us) {
  std::lock_guard lock(mutex_);
  timer_due_ = due_us;
}

void Mailbox::WakeIfDue(int64_t now_us) {
  bool claimed = false;
  {
    std::lock_guard lock(mutex_);
    if (now_us < timer_due_) return;
    woken_ = true;
    claimed = ClaimParkedLocked();
  }
  if (claimed) {
    ready_callback_();
  } else {
    ready_.notify_one();
  }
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
  return TakeLocked(item);
}

Mailbox::WaitResult Mailbox::Take(Item* item) {
  std::lock_guard lock(mutex_);
  if (!closed_ && !woken_ && items_.empty()) return WaitResult::kTimeout;
  return TakeLocked(item);
}

Mailbox::WaitResult Mailbox::TakeLocked(Item* item) {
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

void Mailbox::ServeBy(std::function<void()> ready) {
  std::lock_guard lock(mutex_);
  ready_callback_ = std::move(ready);
  parked_ = false;
}

bool Mailbox::Park() {
  std::lock_guard lock(mutex_);
  if (closed_ || woken_ || !items_.empty()) return false;
  parked_ = true;
  return true;
}

bool Mailbox::ClaimParkedLocked() {
  if (!parked_) return false;
  parked_ = false;
  return true;
}

void Mailbox::Close() {
  std::deque<Item> dropped;
  bool claimed = false;
  {
    std::lock_guard lock(mutex_);
    closed_ = true;
    dropped.swap(items_);
    queued_per_source_.clear();
    claimed = ClaimParkedLocked();
  }
  ready_.notify_all();
  // A parked owner gets one more turn, in which it sees the close.
  if (claimed) ready_callback_();
  // `dropped` is destroyed here, outside the lock: closures may own messages.
}

size_t Mailbox::size() const {
  std::lock_guard lock(mutex_);
  return items_.size();
}

int Mailbox::waiting() const {
  std::lock_guard lock(mutex_);
  return waiting_;
}

namespace {
thread_local HeldWakeUps* t_held_wake_ups = nullptr;
}  // namespace

HeldWakeUps::HeldWakeUps() : previous_(t_held_wake_ups) { t_held_wake_ups = this; }

HeldWakeUps::~HeldWakeUps() {
  Flush();
  t_held_wake_ups = previous_;
}

HeldWakeUps* HeldWakeUps::OnThisThread() { return t_held_wake_ups; }

void HeldWakeUps::Hold(std::shared_ptr<Mailbox> mailbox) {
  // A handful of threads of their own at most: a scan beats a set.
  if (std::find(held_.begin(), held_.end(), mailbox) == held_.end()) held_.push_back(std::move(mailbox));
}

void HeldWakeUps::Flush() {
  // Swapped out first: a woken owner's executor may run code that holds
  // again on this thread.
  std::vector<std::shared_ptr<Mailbox>> held;
  held.swap(held_);
  for (const auto& mailbox : held) mailbox->NotifyIfWaiting();
}

}  // namespace omniform::agents
