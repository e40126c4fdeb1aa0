#pragma once
// Collision recovery of paper §I ("simple decentralized, reactive controllers
// for obstacle avoidance, collision recovery and pursuing targets") and the
// collision-recovery submode of Fig. 1: back off, then turn away.
//
// A pure function of the time since the collision detector fired and of the
// bearing β of the contact in the body frame, latched when it fired. The
// truck moves away from the contact: in reverse (m = −1) when the contact is
// ahead (|β| ≤ π/2), forwards (m = +1) when it is behind — backing into a
// contact behind the truck pushes it further in, and a truck pinned that way
// never gets out:
//   [0, back_time)                     v = m · back_speed, ω = 0           straight away;
//   [back_time, back_time + turn_time) v = m · back_speed, ω = m · s · turn_rate
//                                      (s = +1 for a contact on the left, β ≥ 0):
//                                      the end of the truck nearest the contact
//                                      swings away from it while the truck still
//                                      moves away — a car cannot turn in place;
//   after                              v = ω = 0, done (the hybrid controller
//                                      leaves the mode, whatever the detector
//                                      still says: the manoeuvre is bounded).
// turn_rate must respect the truck: turn_rate ≤ back_speed / R_min, or the
// saturation of truck_limits.h clips it.
//
// Units: metres, seconds, radians.

#include "omniform/controllers/controller_types.h"

namespace omniform::controllers {

struct CollisionRecoveryParams {
  double back_speed = 0.2;  ///< [m/s] > 0
  double back_time = 1.0;   ///< [s] > 0
  double turn_time = 1.5;   ///< [s] ≥ 0
  double turn_rate = 0.3;   ///< [rad/s] ≥ 0
};

struct RecoveryCommand {
  VelocityCommand command;
  bool done = false;  ///< the manoeuvre is over
};

/// Throws std::invalid_argument naming the field when a parameter is out of
/// range. A negative or NaN time counts as 0 (the manoeuvre starts).
RecoveryCommand RecoverFromCollision(double time_since_collision, double contact_bearing,
                                     const CollisionRecoveryParams& params);

}  // namespace omniform::controllers
