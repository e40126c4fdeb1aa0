#pragma once
// Pursue a target (paper §I: reactive controllers for "pursuing targets"):
// drive towards a point given in the body frame and stop at a standoff
// distance from it. Also the goal-seeking part of autonomous navigation.
//
// With the target at range r and bearing β:
//   v = clamp(k_v (r − r_standoff), 0, v_max) · max(0.25, (1 + cos β) / 2)
//   ω = clamp(k_ω β, ±ω_max)
// The speed factor slows the robot while it turns towards a target behind
// it but keeps it rolling (a car-like robot cannot turn at v = 0).
//
// Units: metres, seconds, radians; the target in the body frame from the centre.

#include "omniform/controllers/controller_types.h"

namespace omniform::controllers {

struct TargetPursuitParams {
  double standoff = 0.5;       ///< [m] ≥ 0: v = 0 within it
  double speed_gain = 0.5;     ///< k_v [1/s] > 0
  double turn_gain = 1.5;      ///< k_ω [1/s] > 0
  double max_speed = 0.5;      ///< v_max [m/s] > 0
  double max_turn_rate = 1.0;  ///< ω_max [rad/s] > 0
};

/// Throws std::invalid_argument naming the field on a bad parameter. A
/// non-finite target gives a zero command.
VelocityCommand PursueTarget(const BodyPoint& target, const TargetPursuitParams& params);

}  // namespace omniform::controllers
