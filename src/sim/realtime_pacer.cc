#include "omniform/sim/realtime_pacer.h"

#include <algorithm>
#include <stdexcept>

namespace omniform::sim {

RealtimePacer::RealtimePacer(std::chrono::nanoseconds period) : period_(period) {
  if (period.count() <= 0) throw std::invalid_argument("RealtimePacer: the period must be positive");
}

void RealtimePacer::Start(Clock::time_point now) {
  next_deadline_ = now + period_;
  stats_ = {};
}

void RealtimePacer::Stepped(Clock::time_point now) {
  const std::chrono::nanoseconds lateness = std::max(std::chrono::nanoseconds(0), now - next_deadline_);
  ++stats_.steps;
  stats_.max_lateness = std::max(stats_.max_lateness, lateness);
  if (lateness >= period_) {
    // Give the lost time up once rather than catch up with a burst of steps.
    ++stats_.overruns;
    stats_.dropped_lateness += lateness;
    next_deadline_ = now + period_;
    return;
  }
  next_deadline_ += period_;
}

}  // namespace omniform::sim
