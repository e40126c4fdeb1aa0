#pragma once
// RealtimePacer: when the simulator's real-time mode takes its next step
// (docs/DESIGN.md "Time": real-time mode steps on the wall clock).
//
// Steps fall on absolute deadlines of the monotonic clock, start + k·period,
// never "a period after the previous step": the time a step takes (physics,
// rendering, publishing) and the wake-up latency of the thread that waits
// for the deadline then shorten the next wait instead of adding up, so the
// simulated time keeps pace with the wall clock over a run however long.
// A step taken late by less than one period keeps the schedule (the next
// wait is shorter). A step taken a whole period or more late (the machine
// could not keep up, or the process was stopped) is an overrun: it is
// counted, and the schedule restarts from that step, so that the lost time
// is given up once — counted in dropped_lateness — instead of being made
// up by a burst of steps (the same rule as ROS's ros::Rate).
//
// Pure: no threads, no sleeping; the caller reads the clock and waits.
// Units: std::chrono::steady_clock time points and durations.

#include <chrono>
#include <cstdint>

namespace omniform::sim {

struct PacerStats {
  int64_t steps = 0;                              ///< steps taken after Start()
  uint64_t overruns = 0;                          ///< steps a whole period or more late
  std::chrono::nanoseconds dropped_lateness{0};   ///< lateness given up at the overruns
  std::chrono::nanoseconds max_lateness{0};       ///< the latest step's lateness
};

class RealtimePacer {
 public:
  using Clock = std::chrono::steady_clock;

  /// Throws std::invalid_argument for a period that is not positive.
  explicit RealtimePacer(std::chrono::nanoseconds period);

  /// Anchors the schedule: step k is due at `now` + k·period.
  void Start(Clock::time_point now);

  /// When the next step is due.
  Clock::time_point NextDeadline() const { return next_deadline_; }
  /// Whether the next step is due at `now`.
  bool Due(Clock::time_point now) const { return now >= next_deadline_; }

  /// Records that the next step was taken at `now` (>= NextDeadline()) and
  /// schedules the one after it (see the header's rules).
  void Stepped(Clock::time_point now);

  const PacerStats& stats() const { return stats_; }
  std::chrono::nanoseconds period() const { return period_; }

 private:
  std::chrono::nanoseconds period_;
  Clock::time_point next_deadline_{};
  PacerStats stats_;
};

}  // namespace omniform::sim
