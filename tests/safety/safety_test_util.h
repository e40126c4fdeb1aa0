#pragma once
// Shared by the safety tests: a world point as the truck perceives it.
#include <cmath>

#include <Eigen/Core>

#include "omniform/controllers/controller_types.h"

namespace omniform::safety::testing {

/// `world` in the body frame of a truck at `pose` (x forward, y left).
inline Eigen::Vector2d BodyPoint(const controllers::Pose& pose, const Eigen::Vector2d& world) {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const Eigen::Vector2d r = world - Eigen::Vector2d(pose.x, pose.y);
  return {c * r.x() + s * r.y(), -s * r.x() + c * r.y()};
}

}  // namespace omniform::safety::testing
