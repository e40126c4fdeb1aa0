#pragma once
// DriveCalibration: a velocity command (v, ω) of the controllers as the
// radio's throttle and steering commands (truck_protocol.h), for one truck.
// Pure: no I/O, no clock.
//
// Throttle (command units, −127..127):
//   |v| < min_speed                 → 0 (neutral)
//   otherwise  t = sign(v) · (dead_band + throttle_per_mps · |v|), rounded,
//   then clipped to [−max_reverse_throttle, max_forward_throttle]
//   (a truck whose ESC needs dead_band units to start rolling).
// Steering: the car-like (bicycle) model of the controllers, ω = v · tan φ / L
// with L the wheelbase, gives the front-wheel angle
//   φ = atan(ω · L / v)          (v ≠ 0; the sign of v handles reversing),
// clipped to ±max_steering_angle of the truck; then
//   s = trim + φ / full_scale_steering_angle · max_steering_command,
// negated when invert_steering, rounded and clipped to ±127 (and to
// ±max_steering_command around the trim). With |v| < min_speed a car cannot
// turn at all: φ = 0, and a nonzero ω is reported as saturated.
// Every clip sets the matching `saturated` flag: the caller tells the truck
// (kFlagSaturated) and counts it. Never NaN: non-finite inputs give neutral.
// Units: m/s, rad/s, rad, metres.

#include "omniform/config/bridge_config.h"
#include "omniform/config/robot_config.h"

namespace omniform::bridge {

struct DriveCommand {
  int throttle = 0;              ///< −127..127
  int steering = 0;              ///< −127..127
  double steering_angle = 0.0;   ///< [rad] φ after the clip, before trim and inversion
  bool throttle_saturated = false;
  bool steering_saturated = false;
  bool saturated() const { return throttle_saturated || steering_saturated; }
};

class DriveCalibration {
 public:
  /// Throws std::invalid_argument for a wheelbase or max steering angle that
  /// is not > 0 (ReadTruckParams guarantees both for a loaded config).
  DriveCalibration(const config::DriveCalibrationConfig& calibration, const config::TruckParams& truck);

  /// (v [m/s], ω [rad/s]) → throttle and steering.
  DriveCommand Map(double v, double omega) const;
  /// The neutral command: throttle 0, steering at the trim.
  DriveCommand Neutral() const;

  /// [rad] φ at max_steering_command (the config's, or the truck's max steering angle).
  double full_scale_steering_angle() const { return full_scale_; }
  const config::DriveCalibrationConfig& config() const { return calibration_; }

 private:
  int SteeringCommand(double steering_angle, bool* clipped) const;

  config::DriveCalibrationConfig calibration_;
  double wheelbase_;
  double max_steering_angle_;
  double full_scale_;
};

}  // namespace omniform::bridge
