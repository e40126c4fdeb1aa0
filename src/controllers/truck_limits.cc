#include "omniform/controllers/truck_limits.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace omniform::controllers {

double TruckLimits::MaxCurvature() const { return std::tan(max_steering_angle) / wheelbase; }
double TruckLimits::MinTurningRadius() const { return wheelbase / std::tan(max_steering_angle); }

namespace {

void Check(bool ok, const char* field, const char* expected, double value) {
  if (ok) return;
  std::ostringstream message;
  message << "TruckLimits." << field << ": expected " << expected << ", got " << value;
  throw std::invalid_argument(message.str());
}

}  // namespace

void ValidateTruckLimits(const TruckLimits& limits) {
  constexpr double kHalfPi = 1.57079632679489661923;
  Check(std::isfinite(limits.wheelbase) && limits.wheelbase > 0, "wheelbase", "a number > 0", limits.wheelbase);
  Check(limits.max_steering_angle > 0 && limits.max_steering_angle < kHalfPi, "max_steering_angle",
        "a number in (0, pi/2)", limits.max_steering_angle);
  Check(std::isfinite(limits.max_speed) && limits.max_speed > 0, "max_speed", "a number > 0", limits.max_speed);
  Check(std::isfinite(limits.max_acceleration) && limits.max_acceleration > 0, "max_acceleration", "a number > 0",
        limits.max_acceleration);
  Check(std::isfinite(limits.velocity_time_constant) && limits.velocity_time_constant >= 0,
        "velocity_time_constant", "a number >= 0", limits.velocity_time_constant);
}

std::string SaturationReport::Describe() const {
  std::string text;
  char buffer[96];
  auto add = [&](const char* what) {
    if (!text.empty()) text += "; ";
    text += what;
  };
  if (speed_clipped || acceleration_clipped) {
    std::snprintf(buffer, sizeof buffer, "%s v %.2f->%.2f m/s",
                  speed_clipped && acceleration_clipped ? "speed+acceleration"
                  : speed_clipped                        ? "speed"
                                                         : "acceleration",
                  requested.v, command.v);
    add(buffer);
  }
  if (turn_rate_clipped) {
    std::snprintf(buffer, sizeof buffer, "turn rate w %.2f->%.2f rad/s", requested.omega, command.omega);
    add(buffer);
  }
  return text;
}

SaturationReport SaturateCommand(const VelocityCommand& requested, const TruckLimits& limits,
                                 std::optional<double> previous_v, double dt) {
  ValidateTruckLimits(limits);
  if (!(dt >= 0.0)) throw std::invalid_argument("SaturateCommand: dt must be >= 0, got " + std::to_string(dt));
  SaturationReport report;
  report.requested = requested;
  if (!std::isfinite(requested.v) || !std::isfinite(requested.omega) ||
      (previous_v && !std::isfinite(*previous_v))) {
    report.speed_clipped = report.acceleration_clipped = report.turn_rate_clipped = true;
    return report;  // zero command
  }
  double v = std::clamp(requested.v, -limits.max_speed, limits.max_speed);
  report.speed_clipped = v != requested.v;
  if (previous_v) {
    const double step = limits.max_acceleration * dt;
    const double limited = std::clamp(v, *previous_v - step, *previous_v + step);
    report.acceleration_clipped = limited != v;
    v = limited;
  }
  const double max_turn_rate = std::abs(v) * limits.MaxCurvature();
  const double omega = std::clamp(requested.omega, -max_turn_rate, max_turn_rate);
  report.turn_rate_clipped = omega != requested.omega;
  report.command = {v, omega};
  return report;
}

}  // namespace omniform::controllers
