#pragma once
// A car-like (Ackermann) truck as an integrable kinematic model: the robot the
// laws of §III drive in the tests and the simulator's truck kinematics
// (DESIGN.md "Simulator": Clodbuster-like, turning-radius limit, first-order
// velocity response, actuator limits).
//
// State (x, y, θ, v). For a command (v_c, ω_c) held over a step:
//   steering    κ = ω_c / v_c clipped to |κ| ≤ tan φ_max / L (φ = atan(L κ));
//               when |v_c| < 1e-6 the wheels are centred (κ = 0): a car
//               cannot turn on the spot;
//   speed       v̇ = clamp((u − v) / τ, ±a_max),  u = clamp(v_c, ±v_max)
//               (τ = 0: v moves to u at a_max);
//   pose        ẋ = v cos θ, ẏ = v sin θ, θ̇ = v κ          (eq. 1 with ω = v tan φ / L).
// Steering is instantaneous. The step is integrated exactly: v(t) and the
// distance s(t) = ∫v are closed-form (a ramp, then an exponential), and with κ
// constant the pose is the arc of length s and turn κ s.
//
// Units: metres, seconds, radians; pose in the world frame.

#include "omniform/controllers/controller_types.h"
#include "omniform/controllers/truck_limits.h"

namespace omniform::controllers {

/// One held command's effect on the truck (CarLikeTruck::Drive).
struct DriveStep {
  double speed = 0.0;      ///< [m/s] v at the end of the step
  double distance = 0.0;   ///< [m] ∫v over the step (signed)
  double curvature = 0.0;  ///< [1/m] κ steered for the command
  /// The (v, ω) that, held over the step, move a unicycle along the same arc:
  /// (distance / dt, κ · distance / dt). What an observer of the truck's own
  /// motion uses as its executed input (estimators/leader_observer.h).
  VelocityCommand MeanVelocity(double dt) const;
};

class CarLikeTruck {
 public:
  /// What holding `command` for `dt` ≥ 0 seconds does to a truck moving at
  /// `speed`: the closed-form speed profile and the steered curvature above.
  /// A non-finite command is a stop (0, 0). Throws std::invalid_argument for a
  /// negative or non-finite dt.
  static DriveStep Drive(double speed, const VelocityCommand& command, const TruckLimits& limits, double dt);

  /// Throws std::invalid_argument on bad limits or |initial_speed| > max_speed.
  CarLikeTruck(const TruckLimits& limits, const Pose& start, double initial_speed = 0.0);

  /// Holds `command` for `dt` ≥ 0 seconds (throws std::invalid_argument
  /// otherwise); a non-finite command is treated as a stop (0, 0).
  void Step(const VelocityCommand& command, double dt);

  /// The curvature κ [1/m] the truck steers for `command` (see above).
  static double CurvatureForCommand(const VelocityCommand& command, const TruckLimits& limits);

  const Pose& pose() const { return pose_; }
  double speed() const { return speed_; }          ///< [m/s] actual v
  double curvature() const { return curvature_; }  ///< [1/m] of the last step
  double steering_angle() const;                   ///< φ [rad] of the last step
  double angular_velocity() const { return speed_ * curvature_; }  ///< [rad/s] actual ω now
  const TruckLimits& limits() const { return limits_; }

 private:
  TruckLimits limits_;
  Pose pose_;
  double speed_;
  double curvature_ = 0.0;
};

}  // namespace omniform::controllers
