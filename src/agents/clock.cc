#include "omniform/agents/clock.h"

#include <chrono>
#include <vector>

namespace omniform::agents {

int64_t WallClock::NowMicros() const {
  const int64_t now = std::chrono::duration_cast<std::chrono::microseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
  // An NTP step backwards must not make timers or utime go back.
  int64_t last = last_.load(std::memory_order_relaxed);
  while (now > last && !last_.compare_exchange_weak(last, now, std::memory_order_relaxed)) {
  }
  return now > last ? now : last;
}

bool SimulatedClock::Advance(int64_t utime) {
  int64_t now = now_.load(std::memory_order_relaxed);
  bool moved = false;
  while (utime > now) {
    if (now_.compare_exchange_weak(now, utime, std::memory_order_acq_rel)) {
      moved = true;
      break;
    }
  }
  if (!moved) return false;
  std::shared_ptr<const Listeners> listeners;
  {
    std::lock_guard lock(mutex_);
    if (changed_) RebuildLocked();
    listeners = snapshot_;
  }
  for (const auto& wake : *listeners) wake();
  return true;
}

void SimulatedClock::RebuildLocked() {
  auto listeners = std::make_shared<Listeners>();
  listeners->reserve(listeners_.size());
  for (const auto& [id, wake] : listeners_) listeners->push_back(wake);
  snapshot_ = std::move(listeners);
  changed_ = false;
}

SimulatedClock::ListenerId SimulatedClock::AddListener(std::function<void()> wake) {
  std::lock_guard lock(mutex_);
  const ListenerId id = next_id_++;
  listeners_.emplace(id, std::move(wake));
  changed_ = true;
  return id;
}

void SimulatedClock::RemoveListener(ListenerId id) {
  std::lock_guard lock(mutex_);
  if (listeners_.erase(id) > 0) changed_ = true;
}

}  // namespace omniform::agents
