// The run's clock (DESIGN.md "Time"): wall time on hardware, simulated time
// driven by SIM.CLOCK in simulation (like ROS's use_sim_time). Every `utime`
// a message carries and every timer of a live object is read from it.
// Units: microseconds since the clock's epoch (Unix epoch for the wall clock,
// the start of the run for the simulated clock).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

namespace omniform::agents {

class Clock {
 public:
  virtual ~Clock() = default;
  /// Current time in microseconds. Thread-safe, never decreases.
  virtual int64_t NowMicros() const = 0;
  /// True when time advances only through Advance() (simulation).
  virtual bool IsSimulated() const = 0;
};

/// Hardware time: the system clock, made monotonic (never steps back).
class WallClock final : public Clock {
 public:
  int64_t NowMicros() const override;
  bool IsSimulated() const override { return false; }

 private:
  mutable std::atomic<int64_t> last_{0};
};

/// Simulated time: starts at 0 and moves only when the simulator says so.
/// Listeners are called on every advance (a live object's wakes it when the
/// advance makes one of its timers due).
class SimulatedClock final : public Clock {
 public:
  using ListenerId = uint64_t;

  int64_t NowMicros() const override { return now_.load(std::memory_order_acquire); }
  bool IsSimulated() const override { return true; }

  /// Sets the time to `utime` if it is later than now; earlier times (a
  /// reordered or replayed SIM.CLOCK) are ignored. Returns true if it moved.
  bool Advance(int64_t utime);

  /// `wake` is called on the advancing thread after each advance, in the
  /// order the listeners were added: it must be quick, may read NowMicros()
  /// and must not add or remove listeners. A listener removed while an
  /// advance is under way may still be called by that advance.
  ListenerId AddListener(std::function<void()> wake);
  void RemoveListener(ListenerId id);

 private:
  using Listeners = std::vector<std::function<void()>>;
  void RebuildLocked();

  std::atomic<int64_t> now_{0};
  std::mutex mutex_;
  ListenerId next_id_ = 1;
  std::map<ListenerId, std::function<void()>> listeners_;
  // listeners_ in id order, rebuilt by the first advance after a change, so
  // that an advance copies one pointer rather than every listener (a
  // 1 000-robot team has thousands).
  std::shared_ptr<const Listeners> snapshot_ = std::make_shared<const Listeners>();
  bool changed_ = false;
};

}  // namespace omniform::agents
