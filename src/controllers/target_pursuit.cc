#include "omniform/controllers/target_pursuit.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace omniform::controllers {
namespace {

void Check(bool ok, const char* field, const char* expected, double value) {
  if (ok) return;
  std::ostringstream message;
  message << "TargetPursuitParams." << field << ": expected " << expected << ", got " << value;
  throw std::invalid_argument(message.str());
}

}  // namespace

VelocityCommand PursueTarget(const BodyPoint& target, const TargetPursuitParams& params) {
  Check(std::isfinite(params.standoff) && params.standoff >= 0, "standoff", "a number >= 0", params.standoff);
  Check(std::isfinite(params.speed_gain) && params.speed_gain > 0, "speed_gain", "a number > 0", params.speed_gain);
  Check(std::isfinite(params.turn_gain) && params.turn_gain > 0, "turn_gain", "a number > 0", params.turn_gain);
  Check(std::isfinite(params.max_speed) && params.max_speed > 0, "max_speed", "a number > 0", params.max_speed);
  Check(std::isfinite(params.max_turn_rate) && params.max_turn_rate > 0, "max_turn_rate", "a number > 0",
        params.max_turn_rate);
  if (!std::isfinite(target.x) || !std::isfinite(target.y)) return {};
  const double range = std::hypot(target.x, target.y);
  const double bearing = std::atan2(target.y, target.x);
  const double approach = std::clamp(params.speed_gain * (range - params.standoff), 0.0, params.max_speed);
  return {approach * std::max(0.25, 0.5 * (1.0 + std::cos(bearing))),
          std::clamp(params.turn_gain * bearing, -params.max_turn_rate, params.max_turn_rate)};
}

}  // namespace omniform::controllers
