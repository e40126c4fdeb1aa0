#include "omniform/bridge/drive_calibration.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "omniform/bridge/truck_protocol.h"

namespace omniform::bridge {

DriveCalibration::DriveCalibration(const config::DriveCalibrationConfig& calibration,
                                   const config::TruckParams& truck)
    : calibration_(calibration),
      wheelbase_(truck.wheelbase),
      max_steering_angle_(truck.max_steering_angle),
      full_scale_(calibration.full_scale_steering_angle > 0 ? calibration.full_scale_steering_angle
                                                            : truck.max_steering_angle) {
  if (!(wheelbase_ > 0) || !(max_steering_angle_ > 0)) {
    throw std::invalid_argument("DriveCalibration: the truck's wheelbase and max_steering_angle must be > 0");
  }
}

int DriveCalibration::SteeringCommand(double steering_angle, bool* clipped) const {
  double units = steering_angle / full_scale_ * calibration_.max_steering_command;
  if (calibration_.invert_steering) units = -units;
  const double limit = calibration_.max_steering_command;
  const double wire = double{kMaxCommand};
  const double within = std::clamp(units, -limit, limit) + calibration_.steering_trim;
  const double sent = std::clamp(within, -wire, wire);
  // 1e-9: a lock angle exactly at full scale is not a clip.
  if (clipped != nullptr) *clipped = std::abs(units) > limit + 1e-9 || sent != within;
  return static_cast<int>(std::lround(sent));
}

DriveCommand DriveCalibration::Neutral() const {
  DriveCommand command;
  command.steering = SteeringCommand(0.0, nullptr);
  return command;
}

DriveCommand DriveCalibration::Map(double v, double omega) const {
  if (!std::isfinite(v) || !std::isfinite(omega)) {
    DriveCommand neutral = Neutral();
    neutral.throttle_saturated = neutral.steering_saturated = true;
    return neutral;
  }
  DriveCommand command;
  if (std::abs(v) < calibration_.min_speed) {
    command = Neutral();
    command.steering_saturated = omega != 0.0;  // a car does not turn on the spot
    return command;
  }
  // Throttle: dead band plus slope, then the asymmetric limits.
  const double magnitude = calibration_.throttle_dead_band + calibration_.throttle_per_mps * std::abs(v);
  const double limit = v > 0 ? calibration_.max_forward_throttle : calibration_.max_reverse_throttle;
  command.throttle_saturated = magnitude > limit;
  const double throttle = std::copysign(std::min(magnitude, limit), v);
  command.throttle = static_cast<int>(std::lround(throttle));
  // Steering: invert ω = v tan φ / L; atan keeps φ in (−π/2, π/2).
  const double phi = std::atan(omega * wheelbase_ / v);
  command.steering_saturated = std::abs(phi) > max_steering_angle_;
  command.steering_angle = std::clamp(phi, -max_steering_angle_, max_steering_angle_);
  bool clipped = false;
  command.steering = SteeringCommand(command.steering_angle, &clipped);
  command.steering_saturated = command.steering_saturated || clipped;
  return command;
}

}  // namespace omniform::bridge
