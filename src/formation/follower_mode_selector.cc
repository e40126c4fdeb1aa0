#include "omniform/formation/follower_mode_selector.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace omniform::formation {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Below it a zero hysteresis setting still needs a band for the triggers.
constexpr double kMinimumMargin = 1e-9;

std::string Fixed(const char* name, int i, int j) {
  return std::string(name) + std::to_string(i) + std::to_string(j);
}

}  // namespace

double ObstacleLeaderAngle(double leader_bearing, double obstacle_direction) {
  // l_ij points from the leader to the follower: opposite to the bearing at
  // which the follower sees its leader.
  double angle = std::fmod(obstacle_direction - (leader_bearing + kPi), 2.0 * kPi);
  if (angle < 0.0) angle += 2.0 * kPi;
  return angle;
}

bool WakeClearsObstacle(double desired_separation, double desired_bearing, double leader_bearing,
                        double obstacle_distance, double obstacle_direction, double body_half_width) {
  if (!(body_half_width > 0.0) || !std::isfinite(desired_separation) || !std::isfinite(desired_bearing) ||
      !std::isfinite(leader_bearing) || !std::isfinite(obstacle_distance) || !std::isfinite(obstacle_direction)) {
    return false;
  }
  // In the wake: P_j^d behind R_i (cos ψ^d < 0) and off its axis by less
  // than the leader's half-width (taken as the follower's own).
  const bool in_wake = std::cos(desired_bearing) < 0.0 &&
                       desired_separation * std::abs(std::sin(desired_bearing)) < body_half_width;
  if (!in_wake) return false;
  // The obstacle point along (s) and across (h) the line of sight to R_i.
  const double along = obstacle_distance * std::cos(obstacle_direction - leader_bearing);
  const double across = obstacle_distance * std::abs(std::sin(obstacle_direction - leader_bearing));
  const bool on_the_way = along > 0.0 && across < FollowerModeSelector::kWakeWidthFactor * body_half_width;
  return !on_the_way;
}

FollowerModeSelector::FollowerModeSelector(int follower, const config::SwitchingParams& params,
                                           double body_half_width)
    : follower_(follower),
      params_(params),
      margin_(std::max(params.hysteresis, kMinimumMargin)),
      body_half_width_(body_half_width),
      obstacle_near_(params.delta_safe, params.delta_safe + margin_, hybrid::HysteresisSense::kOnBelowLow),
      // On (collinear) below sin 10°, off above sin 12°: two degrees of band.
      thin_triangle_(std::sin(kCollinearAngle), std::sin(kCollinearAngle + 2.0 * kPi / 180.0),
                     hybrid::HysteresisSense::kOnBelowLow),
      obstacle_ahead_(kObstacleAheadAngle, kObstacleBehindAngle, hybrid::HysteresisSense::kOnBelowLow) {
  last_.choice = Single(FollowerMode::kAutonomousNavigation, 0);
  last_.guard = "initial";
}

FollowerModeSelector::LeaderTriggers& FollowerModeSelector::TriggersFor(int leader) {
  auto it = triggers_.find(leader);
  if (it == triggers_.end()) {
    it = triggers_
             .emplace(leader,
                      LeaderTriggers{hybrid::Hysteresis(params_.r1, params_.r1 + margin_,
                                                        hybrid::HysteresisSense::kOnBelowLow),
                                     hybrid::Hysteresis(params_.r2, params_.r2 + margin_,
                                                        hybrid::HysteresisSense::kOnBelowLow)})
             .first;
  }
  return it->second;
}

ControllerChoice FollowerModeSelector::Single(FollowerMode mode, int leader) const {
  ControllerChoice choice;
  choice.mode = mode;
  choice.leader = leader;
  choice.follower = follower_;
  return choice;
}

ModeDecision FollowerModeSelector::Decide(const FollowerObservation& observation,
                                          const ControllerChoice& preferred) {
  // Update every trigger once per step, whatever rule decides.
  std::map<int, const LeaderObservation*> seen;
  for (const LeaderObservation& leader : observation.leaders) {
    if (leader.robot < 1 || leader.robot >= follower_) continue;
    LeaderTriggers& triggers = TriggersFor(leader.robot);
    const bool usable = leader.visible && std::isfinite(leader.separation) && std::isfinite(leader.bearing);
    if (usable) {
      triggers.within_r1.Update(leader.separation);
      triggers.within_r2.Update(leader.separation);
      seen[leader.robot] = &leader;
    } else {
      triggers.within_r1.Reset(false);
      triggers.within_r2.Reset(false);
    }
  }
  for (auto& [robot, triggers] : triggers_) {
    if (seen.count(robot) == 0) {
      triggers.within_r1.Reset(false);
      triggers.within_r2.Reset(false);
    }
  }
  const ObstacleObservation& obstacle = observation.obstacle;
  if (obstacle.valid && std::isfinite(obstacle.distance)) {
    obstacle_near_.Update(obstacle.distance);
    obstacle_ahead_.Update(std::isfinite(obstacle.direction) ? std::abs(std::remainder(obstacle.direction, 2.0 * kPi))
                                                             : kPi);
  } else {
    obstacle_near_.Reset(false);
    obstacle_ahead_.Reset(false);
  }
  const bool collision_onset = obstacle.collision && !collision_flag_;
  collision_flag_ = obstacle.collision;
  const auto within = [&](int robot, bool r1) {
    const auto it = triggers_.find(robot);
    return seen.count(robot) != 0 && it != triggers_.end() &&
           (r1 ? it->second.within_r1.IsOn() : it->second.within_r2.IsOn());
  };
  // Rule 4's leaders in place (header comment), judged whenever H asks for a
  // two-leader controller; not seen both, they count as out of place.
  const bool pair_rule = preferred.LeaderCount() == 2 && std::isfinite(observation.leaders_distance_desired) &&
                         observation.leaders_distance_desired > 0.0;
  if (!pair_rule) {
    leaders_apart_ = false;
  } else if (seen.count(preferred.leader) == 0 || seen.count(preferred.second_leader) == 0) {
    leaders_apart_ = true;
  } else {
    const LeaderObservation& first = *seen.at(preferred.leader);
    const LeaderObservation& second = *seen.at(preferred.second_leader);
    const double distance =
        std::hypot(first.separation * std::cos(first.bearing) - second.separation * std::cos(second.bearing),
                   first.separation * std::sin(first.bearing) - second.separation * std::sin(second.bearing));
    const double error = std::abs(distance - observation.leaders_distance_desired);
    const double bound = kLeaderPlaceTolerance * observation.leaders_distance_desired;
    if (error > bound + margin_) {
      leaders_apart_ = true;
    } else if (error < bound) {
      leaders_apart_ = false;
    }
  }
  // The nearest leader within r2, if any.
  int nearest = 0;
  double nearest_separation = std::numeric_limits<double>::infinity();
  for (const auto& [robot, leader] : seen) {
    if (within(robot, false) && leader->separation < nearest_separation) {
      nearest = robot;
      nearest_separation = leader->separation;
    }
  }

  ModeDecision decision;
  if (collision_onset) {
    decision = {Single(FollowerMode::kCollisionRecovery, 0), "collision detected"};
  } else if (std::isfinite(observation.safety_hold_bearing)) {
    decision = {Single(FollowerMode::kCollisionRecovery, 0), "held by the safety filter"};
  } else if (nearest == 0) {
    decision = {Single(FollowerMode::kAutonomousNavigation, 0), "no leader within r2"};
  } else {
    // The leader a one-leader controller uses: H's if within r2 (of two, the
    // nearer, as Fig. 6 does), else the nearest leader within r2.
    const int own = preferred.leader;
    int single = 0;
    double best = std::numeric_limits<double>::infinity();
    for (int robot : {preferred.leader, preferred.second_leader}) {
      if (robot != 0 && within(robot, false) && seen.at(robot)->separation < best) {
        single = robot;
        best = seen.at(robot)->separation;
      }
    }
    if (single == 0) single = nearest;
    const bool obstacle_side =
        obstacle.valid && ObstacleLeaderAngle(seen.at(single)->bearing, obstacle.direction) < kPi;
    const bool staying_in_sdoc = last_.choice.mode == FollowerMode::kSeparationObstacle &&
                                 last_.choice.leader == single;
    // The wake rule gates the entry only: once in SD_oC the robot leaves it
    // by δ_safe or by passing the obstacle, as without it.
    const LeaderObservation& leader = *seen.at(single);
    const bool wake_clears =
        obstacle.valid && WakeClearsObstacle(leader.desired_separation, leader.desired_bearing, leader.bearing,
                                             obstacle.distance, obstacle.direction, body_half_width_);
    if (obstacle_near_.IsOn() && obstacle_ahead_.IsOn() && ((obstacle_side && !wake_clears) || staying_in_sdoc)) {
      decision = {Single(FollowerMode::kSeparationObstacle, single),
                  Fixed("delta < delta_safe, beta_", single, follower_) + "o < pi, l" +
                      std::to_string(single) + std::to_string(follower_) + " < r2"};
    } else if (preferred.LeaderCount() == 2 && !leaders_apart_ && within(preferred.leader, true) &&
               within(preferred.second_leader, true) &&
               !thin_triangle_.Update(std::abs(std::sin(seen.at(preferred.leader)->bearing -
                                                        seen.at(preferred.second_leader)->bearing))) &&
               !observation.places_moving) {
      decision = {preferred, Fixed("l", preferred.leader, follower_) + " < r1 and " +
                                 Fixed("l", preferred.second_leader, follower_) + " < r1"};
    } else {
      std::string guard = Fixed("l", single, follower_) + " < r2";
      if (preferred.LeaderCount() == 2 && leaders_apart_) {
        guard += ", R" + std::to_string(preferred.leader) + " and R" + std::to_string(preferred.second_leader) +
                 " out of place";
      } else if (preferred.LeaderCount() == 2 && observation.places_moving) {
        guard += ", places moving to the new formation";
      } else if (preferred.LeaderCount() == 2 &&
                 (within(preferred.leader, false) || within(preferred.second_leader, false))) {
        guard += within(preferred.leader, true) && within(preferred.second_leader, true)
                     ? ", leaders collinear"
                     : ", the other leader beyond r1";
      } else if (single != own) {
        guard += ", l" + std::to_string(own) + std::to_string(follower_) + " beyond r2";
      }
      if (obstacle_near_.IsOn() && obstacle_ahead_.IsOn() && obstacle_side && wake_clears) {
        guard += ", obstacle beside the wake of R" + std::to_string(single);
      }
      decision = {Single(FollowerMode::kSeparationBearing, single), guard};
    }
  }
  if (decision.choice == last_.choice) decision.guard = last_.guard;  // no transition: keep its reason
  last_ = decision;
  return decision;
}

}  // namespace omniform::formation
