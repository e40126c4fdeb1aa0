#pragma once
// The reactive explorer of paper §VI-B.3: instead of a planned g(t), the lead
// robot wanders through the environment "by running a simple reactive
// obstacle avoider [43]" — straight ahead at the explorer's speed while
// nothing is near, bending away from the nearest obstacle point when one is
// within avoid_distance (obstacle_avoider.h, with stop_distance = 0.3 ·
// avoid_distance). A pure function of the obstacle input: no time, no memory.
//
// Units: metres, seconds, radians; the obstacle point in the leader's body frame.

#include "omniform/controllers/controller_types.h"
#include "omniform/controllers/obstacle_avoider.h"

namespace omniform::controllers {

/// Mirrors config::ExplorerParams (config_adapters.h converts).
struct ReactiveExplorerParams {
  double speed = 0.3;           ///< [m/s] > 0, cruise speed
  double avoid_distance = 1.0;  ///< [m] > 0
  double max_turn_rate = 0.5;   ///< [rad/s] > 0
};

/// The leader's (v, ω). Throws std::invalid_argument naming the field on bad parameters.
VelocityCommand ExploreReactively(const ObstacleReading& obstacle, const ReactiveExplorerParams& params);

}  // namespace omniform::controllers
