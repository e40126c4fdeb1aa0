#include "omniform/controllers/obstacle_avoider.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace omniform::controllers {

void ValidateObstacleAvoiderParams(const ObstacleAvoiderParams& params) {
  auto fail = [](const char* field, const char* expected, double value) {
    std::ostringstream message;
    message << "ObstacleAvoiderParams." << field << ": expected " << expected << ", got " << value;
    throw std::invalid_argument(message.str());
  };
  if (!(std::isfinite(params.avoid_distance) && params.avoid_distance > 0))
    fail("avoid_distance", "a number > 0", params.avoid_distance);
  if (!(params.stop_distance > 0 && params.stop_distance < params.avoid_distance))
    fail("stop_distance", "a number in (0, avoid_distance)", params.stop_distance);
  if (!(std::isfinite(params.max_turn_rate) && params.max_turn_rate > 0))
    fail("max_turn_rate", "a number > 0", params.max_turn_rate);
}

VelocityCommand AvoidObstacle(const VelocityCommand& nominal, const ObstacleReading& obstacle,
                              const ObstacleAvoiderParams& params) {
  ValidateObstacleAvoiderParams(params);
  if (!obstacle.valid || !std::isfinite(obstacle.nearest.x) || !std::isfinite(obstacle.nearest.y)) return nominal;
  const double range = std::hypot(obstacle.nearest.x, obstacle.nearest.y);
  // Ahead of the direction of travel: x > 0 forwards, x < 0 when reversing.
  const double along = nominal.v >= 0.0 ? obstacle.nearest.x : -obstacle.nearest.x;
  if (range >= params.avoid_distance || along <= 0.0) return nominal;
  const double closeness =
      std::clamp((params.avoid_distance - range) / (params.avoid_distance - params.stop_distance), 0.0, 1.0);
  const double frontness = range > 0.0 ? along / range : 1.0;  // |cos β| for points ahead
  // Left of the direction of travel: the robot's left forwards, its right in reverse.
  const double side = (obstacle.nearest.y > 0.0) == (nominal.v >= 0.0) ? 1.0 : -1.0;
  VelocityCommand command;
  command.v = nominal.v * (1.0 - 0.8 * closeness * frontness);
  command.omega = (1.0 - closeness) * nominal.omega -
                  side * params.max_turn_rate * closeness * (0.5 + 0.5 * frontness);
  return command;
}

}  // namespace omniform::controllers
