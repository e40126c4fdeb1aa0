#pragma once
// The reactive obstacle avoider of paper §I and §VI-B.3 ("a simple reactive
// obstacle avoider [43] on the leader"): it bends a nominal command away from
// the nearest obstacle point. The leader's explorer (reactive_explorer.h) and
// autonomous navigation (autonomous_navigation.h) are built on it.
//
// With the nearest point at range r and bearing β in the body frame, only
// points ahead of the direction of travel count (|β| < π/2 when v ≥ 0, behind
// when reversing). closeness c = clamp((r_avoid − r) / (r_avoid − r_stop), 0, 1)
// and frontness f = |cos β|:
//   v = v_nom · (1 − 0.8 c f)                 slows, never below 20 %, so that
//                                             a car-like robot can still turn;
//   ω = (1 − c) ω_nom − s · ω_max · c · (0.5 + 0.5 f),
// where s = +1 for an obstacle left of the direction of travel and −1
// otherwise (forwards: β > 0 is left; a point dead ahead is passed on its
// right, the robot turns left). No obstacle (or
// r ≥ r_avoid): the nominal command unchanged.
//
// Units: metres, seconds, radians; points in the body frame (x forward, y left).

#include "omniform/controllers/controller_types.h"

namespace omniform::controllers {

/// The nearest obstacle point as the edge detector reports it (obstacle_t).
struct ObstacleReading {
  bool valid = false;  ///< false: nothing within sensing range
  BodyPoint nearest;   ///< [m] body frame, from the robot's centre
};

struct ObstacleAvoiderParams {
  double avoid_distance = 1.0;  ///< r_avoid [m]: nearer points bend the command
  double stop_distance = 0.3;   ///< r_stop [m], < avoid_distance: full avoidance
  double max_turn_rate = 0.5;   ///< ω_max [rad/s] of the avoidance term
};

/// Throws std::invalid_argument naming the field unless 0 < stop_distance <
/// avoid_distance and max_turn_rate > 0 (all finite).
void ValidateObstacleAvoiderParams(const ObstacleAvoiderParams& params);

VelocityCommand AvoidObstacle(const VelocityCommand& nominal, const ObstacleReading& obstacle,
                              const ObstacleAvoiderParams& params);

}  // namespace omniform::controllers
