#include "omniform/controllers/controller_types.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace omniform::controllers {

double WrapAngle(double angle) {
  constexpr double kPi = 3.14159265358979323846;
  if (angle > -kPi && angle <= kPi) return angle;  // the common case, exact
  double wrapped = std::remainder(angle, 2.0 * kPi);
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

const char* ToString(ControlStatus status) {
  switch (status) {
    case ControlStatus::kOk:
      return "ok";
    case ControlStatus::kSingular:
      return "singular";
    case ControlStatus::kInvalidState:
      return "invalid_state";
  }
  return "unknown";
}

namespace {

void CheckPositive(const char* name, double value) {
  if (std::isfinite(value) && value > 0.0) return;
  std::ostringstream message;
  message << "ControllerGains." << name << " must be finite and > 0, got " << value;
  throw std::invalid_argument(message.str());
}

void CheckNonNegative(const char* name, double value) {
  if (std::isfinite(value) && value >= 0.0) return;
  std::ostringstream message;
  message << "ControllerGains." << name << " must be finite and >= 0, got " << value;
  throw std::invalid_argument(message.str());
}

}  // namespace

void ValidateGains(const ControllerGains& gains) {
  CheckPositive("k1", gains.k1);
  CheckPositive("k2", gains.k2);
  CheckPositive("ko", gains.ko);
  CheckPositive("d", gains.d);
  CheckNonNegative("rejoin_fraction", gains.rejoin_fraction);
  CheckNonNegative("closing_deceleration", gains.closing_deceleration);
  CheckNonNegative("closing_delay", gains.closing_delay);
}

}  // namespace omniform::controllers
