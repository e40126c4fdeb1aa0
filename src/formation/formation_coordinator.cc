#include "omniform/formation/formation_coordinator.h"

#include <algorithm>
#include <cmath>

namespace omniform::formation {

FormationCoordinator::FormationCoordinator(const config::FormationsConfig& formations, double hysteresis)
    : initial_(formations.initial),
      on_obstacle_(formations.on_obstacle),
      ahead_half_angle_(formations.ahead_half_angle),
      clear_time_(formations.clear_time),
      switch_distance_(formations.switch_distance),
      hysteresis_(std::max(hysteresis, 1e-9)),
      obstacle_ahead_(formations.switch_distance, formations.switch_distance + std::max(hysteresis, 1e-9),
                      hybrid::HysteresisSense::kOnBelowLow) {
  current_.formation = initial_;
  current_.guard = "initial";
}

FormationCoordinator::Decision FormationCoordinator::Update(double time_s,
                                                            const ObstacleObservation& leader_obstacle) {
  current_.changed = false;
  if (on_obstacle_.empty() || on_obstacle_ == initial_) return current_;
  const bool ahead = leader_obstacle.valid && std::isfinite(leader_obstacle.distance) &&
                     std::isfinite(leader_obstacle.direction) &&
                     std::abs(std::remainder(leader_obstacle.direction, 2.0 * 3.14159265358979323846)) <=
                         ahead_half_angle_;
  const bool near = ahead ? obstacle_ahead_.Update(leader_obstacle.distance) : (obstacle_ahead_.Reset(false), false);
  // In on_obstacle the team is passing what it switched for: its walls are
  // abeam of R1 inside a passage and behind it on the way out, never ahead.
  // Any obstacle point within switch_distance + hysteresis, in any direction,
  // keeps the clear timer from starting; otherwise R1 would call the passage
  // clear while it is still in it, and the followers would spread into the
  // triangle between its walls.
  const bool valid = leader_obstacle.valid && std::isfinite(leader_obstacle.distance);
  const bool still_passing = current_.formation == on_obstacle_ && valid &&
                             leader_obstacle.distance <= switch_distance_ + hysteresis_;
  if (near || still_passing) clear_since_ = time_s;
  if (current_.formation == initial_ && near) {
    current_.formation = on_obstacle_;
    current_.guard = "obstacle ahead of R1 within switch_distance";
    current_.changed = true;
    ++current_.seq;
  } else if (current_.formation == on_obstacle_ && !near && time_s - clear_since_ >= clear_time_) {
    current_.formation = initial_;
    current_.guard = "nothing ahead of R1 for clear_s";
    current_.changed = true;
    ++current_.seq;
  }
  return current_;
}

}  // namespace omniform::formation
