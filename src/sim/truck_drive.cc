#include "omniform/sim/truck_drive.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "omniform/controllers/car_like_model.h"

namespace omniform::sim {

TruckDrive::TruckDrive(const controllers::TruckLimits& limits, double mass, double inertia, double half_length,
                       double physics_step)
    : limits_(limits), mass_(mass), inertia_(inertia), step_(physics_step) {
  controllers::ValidateTruckLimits(limits_);
  if (!(mass > 0.0) || !(inertia > 0.0) || !(half_length > 0.0) || !(physics_step > 0.0)) {
    throw std::invalid_argument("TruckDrive: mass, inertia, half_length and physics_step must be > 0, got " +
                                std::to_string(mass) + ", " + std::to_string(inertia) + ", " +
                                std::to_string(half_length) + ", " + std::to_string(physics_step));
  }
  const double tau = limits_.velocity_time_constant;
  // Exactly the expression CarLikeTruck evaluates for a step without a ramp.
  decay_ = tau > 0.0 ? std::exp(-step_ / tau) : 0.0;
  max_drive_ = mass_ * limits_.max_acceleration * step_;
  max_tyre_ = kTyreFriction * mass_ * kGravity * step_;
  max_turn_ = max_tyre_ * half_length;
}

void TruckDrive::SetCommand(const controllers::VelocityCommand& command) {
  const bool finite = std::isfinite(command.v) && std::isfinite(command.omega);
  command_ = finite ? command : controllers::VelocityCommand{};
  target_ = std::clamp(command_.v, -limits_.max_speed, limits_.max_speed);
  curvature_ = controllers::CarLikeTruck::CurvatureForCommand(command_, limits_);
}

double TruckDrive::SpeedAfterStep(double speed) const {
  // CarLikeTruck's IntegrateSpeed (car_like_model.cc), term for term, with
  // the exponential of a full step taken from the table.
  const double v0 = std::clamp(speed, -limits_.max_speed, limits_.max_speed);
  const double a = limits_.max_acceleration, tau = limits_.velocity_time_constant;
  const double error = target_ - v0;
  const double sign = error >= 0.0 ? 1.0 : -1.0;
  const double ramp_time = std::max(0.0, (std::abs(error) - a * tau) / a);
  if (step_ <= ramp_time) return v0 + sign * a * step_;
  const double v1 = v0 + sign * a * ramp_time;
  if (tau <= 0.0) return target_;
  const double decay = ramp_time > 0.0 ? std::exp(-(step_ - ramp_time) / tau) : decay_;
  return target_ - (target_ - v1) * decay;
}

DriveImpulse TruckDrive::Impulse(double forward_speed, double lateral_speed, double angular_velocity) const {
  const double speed = SpeedAfterStep(forward_speed);
  DriveImpulse impulse;
  impulse.forward = std::clamp(mass_ * (speed - forward_speed), -max_drive_, max_drive_);
  impulse.lateral = std::clamp(-mass_ * lateral_speed, -max_tyre_, max_tyre_);
  impulse.angular = std::clamp(inertia_ * (speed * curvature_ - angular_velocity), -max_turn_, max_turn_);
  return impulse;
}

}  // namespace omniform::sim
