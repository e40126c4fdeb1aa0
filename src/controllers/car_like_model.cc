#include "omniform/controllers/car_like_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "omniform/controllers/unicycle_model.h"

namespace omniform::controllers {
namespace {

struct SpeedProfile {
  double speed;     // v(dt)
  double distance;  // ∫_0^dt v
};

// v̇ = clamp((target − v)/τ, ±a) from v0 over dt, in closed form.
SpeedProfile IntegrateSpeed(double v0, double target, double tau, double acceleration, double dt) {
  const double error = target - v0;
  const double sign = error >= 0.0 ? 1.0 : -1.0;
  // The lag asks for |error|/τ; above a the ramp at a_max rules until |error| = a τ.
  const double ramp_time = std::max(0.0, (std::abs(error) - acceleration * tau) / acceleration);
  if (dt <= ramp_time) return {v0 + sign * acceleration * dt, v0 * dt + 0.5 * sign * acceleration * dt * dt};
  const double v1 = v0 + sign * acceleration * ramp_time;
  const double s1 = v0 * ramp_time + 0.5 * sign * acceleration * ramp_time * ramp_time;
  const double rest = dt - ramp_time;
  if (tau <= 0.0) return {target, s1 + target * rest};
  const double remaining = target - v1;
  const double decay = std::exp(-rest / tau);
  return {target - remaining * decay, s1 + target * rest - remaining * tau * (1.0 - decay)};
}

}  // namespace

CarLikeTruck::CarLikeTruck(const TruckLimits& limits, const Pose& start, double initial_speed)
    : limits_(limits), pose_(start), speed_(initial_speed) {
  ValidateTruckLimits(limits_);
  if (!(std::abs(initial_speed) <= limits_.max_speed)) {
    throw std::invalid_argument("CarLikeTruck: |initial_speed| must be <= max_speed, got " +
                                std::to_string(initial_speed));
  }
}

double CarLikeTruck::CurvatureForCommand(const VelocityCommand& command, const TruckLimits& limits) {
  if (!std::isfinite(command.v) || !std::isfinite(command.omega) || std::abs(command.v) < 1e-6) return 0.0;
  const double max_curvature = limits.MaxCurvature();
  return std::clamp(command.omega / command.v, -max_curvature, max_curvature);
}

double CarLikeTruck::steering_angle() const { return std::atan(limits_.wheelbase * curvature_); }

VelocityCommand DriveStep::MeanVelocity(double dt) const {
  if (!(dt > 0.0)) return {};
  return {distance / dt, curvature * distance / dt};
}

DriveStep CarLikeTruck::Drive(double speed, const VelocityCommand& command, const TruckLimits& limits, double dt) {
  if (!(dt >= 0.0) || !std::isfinite(dt)) {
    throw std::invalid_argument("CarLikeTruck::Drive: dt must be finite and >= 0, got " + std::to_string(dt));
  }
  const bool finite = std::isfinite(command.v) && std::isfinite(command.omega);
  const double target = finite ? std::clamp(command.v, -limits.max_speed, limits.max_speed) : 0.0;
  const SpeedProfile profile = IntegrateSpeed(speed, target, limits.velocity_time_constant, limits.max_acceleration, dt);
  return {profile.speed, profile.distance, CurvatureForCommand(command, limits)};
}

void CarLikeTruck::Step(const VelocityCommand& command, double dt) {
  if (!(dt >= 0.0)) throw std::invalid_argument("CarLikeTruck::Step: dt must be >= 0, got " + std::to_string(dt));
  const DriveStep step = Drive(speed_, command, limits_, dt);
  curvature_ = step.curvature;
  // Constant κ: the pose moves along the arc of length s and turn κ s.
  pose_ = StepUnicycle(pose_, {step.distance, step.curvature * step.distance}, 1.0);
  speed_ = step.speed;
}

}  // namespace omniform::controllers
