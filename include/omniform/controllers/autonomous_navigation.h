#pragma once
// Autonomous navigation (paper §IV-A: "the set of control behaviors that a
// robot may exhibit when there is no leader within its field-of-view"; the
// AutonNavig mode of Figs. 6–7): the robot heads for where it last saw a
// leader, avoiding obstacles, until a leader is back within r2 and the
// switching logic returns it to a formation mode.
//
//   goal known   AvoidObstacle(PursueTarget(goal))  (target_pursuit.h, obstacle_avoider.h)
//   no goal      stop (v = ω = 0): with an omnidirectional camera nothing is
//                gained by turning, and wandering off makes reacquisition harder.
// The goal is a point in the robot's body frame (the caller dead-reckons the
// last leader position into it).
//
// Units: metres, seconds, radians.

#include <optional>

#include "omniform/controllers/controller_types.h"
#include "omniform/controllers/obstacle_avoider.h"
#include "omniform/controllers/target_pursuit.h"

namespace omniform::controllers {

struct AutonomousNavigationParams {
  TargetPursuitParams pursuit;
  ObstacleAvoiderParams avoider;
};

/// Throws std::invalid_argument on bad parameters (the messages of the two parts).
VelocityCommand NavigateAutonomously(const std::optional<BodyPoint>& goal, const ObstacleReading& obstacle,
                                     const AutonomousNavigationParams& params);

}  // namespace omniform::controllers
