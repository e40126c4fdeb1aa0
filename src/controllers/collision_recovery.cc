#include "omniform/controllers/collision_recovery.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace omniform::controllers {
namespace {

constexpr double kPi = 3.14159265358979323846;

void Check(bool ok, const char* field, const char* expected, double value) {
  if (ok) return;
  std::ostringstream message;
  message << "CollisionRecoveryParams." << field << ": expected " << expected << ", got " << value;
  throw std::invalid_argument(message.str());
}

}  // namespace

RecoveryCommand RecoverFromCollision(double time_since_collision, double contact_bearing,
                                     const CollisionRecoveryParams& params) {
  Check(std::isfinite(params.back_speed) && params.back_speed > 0, "back_speed", "a number > 0", params.back_speed);
  Check(std::isfinite(params.back_time) && params.back_time > 0, "back_time", "a number > 0", params.back_time);
  Check(std::isfinite(params.turn_time) && params.turn_time >= 0, "turn_time", "a number >= 0", params.turn_time);
  Check(std::isfinite(params.turn_rate) && params.turn_rate >= 0, "turn_rate", "a number >= 0", params.turn_rate);
  const double t = time_since_collision > 0.0 ? time_since_collision : 0.0;  // NaN → 0
  const double bearing = WrapAngle(contact_bearing);
  // NaN bearing: taken as ahead on the right (reverse, swing left).
  const double away = std::abs(bearing) > 0.5 * kPi ? 1.0 : -1.0;
  if (t < params.back_time) return {{away * params.back_speed, 0.0}, false};
  if (t < params.back_time + params.turn_time) {
    const double side = bearing >= 0.0 ? 1.0 : -1.0;
    return {{away * params.back_speed, away * side * params.turn_rate}, false};
  }
  return {{}, true};
}

}  // namespace omniform::controllers
