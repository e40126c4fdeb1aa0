#include "omniform/controllers/reactive_explorer.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace omniform::controllers {

VelocityCommand ExploreReactively(const ObstacleReading& obstacle, const ReactiveExplorerParams& params) {
  if (!(std::isfinite(params.speed) && params.speed > 0)) {
    std::ostringstream message;
    message << "ReactiveExplorerParams.speed: expected a number > 0, got " << params.speed;
    throw std::invalid_argument(message.str());
  }
  ObstacleAvoiderParams avoider;
  avoider.avoid_distance = params.avoid_distance;
  avoider.stop_distance = 0.3 * params.avoid_distance;
  avoider.max_turn_rate = params.max_turn_rate;
  return AvoidObstacle({params.speed, 0.0}, obstacle, avoider);
}

}  // namespace omniform::controllers
