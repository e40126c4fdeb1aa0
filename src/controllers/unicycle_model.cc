#include "omniform/controllers/unicycle_model.h"

#include <cmath>

namespace omniform::controllers {

PoseRate UnicycleRate(const Pose& pose, const VelocityCommand& command) {
  return {command.v * std::cos(pose.theta), command.v * std::sin(pose.theta), command.omega};
}

Pose StepUnicycle(const Pose& pose, const VelocityCommand& command, double dt) {
  const double turn = command.omega * dt;
  const double distance = command.v * dt;
  // Chord of the arc: length distance · sinc(turn/2), direction θ + turn/2;
  // exact for any turn and smooth through turn = 0.
  const double half = 0.5 * turn;
  const double sinc = std::abs(half) < 1e-4 ? 1.0 - half * half / 6.0 : std::sin(half) / half;
  const double chord = distance * sinc;
  return {pose.x + chord * std::cos(pose.theta + half), pose.y + chord * std::sin(pose.theta + half),
          pose.theta + turn};
}

}  // namespace omniform::controllers
