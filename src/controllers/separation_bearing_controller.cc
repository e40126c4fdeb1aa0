#include "omniform/controllers/separation_bearing_controller.h"

#include <algorithm>
#include <cmath>

#include "control_output.h"

namespace omniform::controllers {

VelocityCommand SolveSeparationBearing(const SeparationBearingState& state, double p_separation,
                                       double p_bearing, const VelocityCommand& leader_velocity, double d) {
  const double l = state.separation;
  const double gamma = state.bearing + state.relative_heading;  // wrapping is not needed inside sin/cos
  const double cos_gamma = std::cos(gamma);
  const double sin_gamma = std::sin(gamma);
  // q = p − F1
  const double q1 = p_separation + leader_velocity.v * std::cos(state.bearing);
  const double q2 = p_bearing - (leader_velocity.v * std::sin(state.bearing) / l - leader_velocity.omega);
  return {cos_gamma * q1 - l * sin_gamma * q2, (sin_gamma * q1 + l * cos_gamma * q2) / d};
}

double RejoinBearingWeight(double separation, double desired_separation, double rejoin_fraction) {
  if (!(rejoin_fraction > 0.0)) return 1.0;  // the paper's constant k2
  const double error = std::abs(desired_separation - separation);
  const double near = rejoin_fraction * desired_separation;
  if (!(error > near)) return 1.0;  // also for a NaN separation (the law reports it)
  return (near / error) * (near / error);
}

double ClosingSpeedBound(double distance, double deceleration, double delay) {
  if (!(distance > 0.0)) return 0.0;
  // The positive root of c² / 2a + τ' c = D.
  return deceleration * (std::sqrt(delay * delay + 2.0 * distance / deceleration) - delay);
}

ControlOutput SeparationBearingControl(const SeparationBearingState& state,
                                       const SeparationBearingTarget& desired,
                                       const std::optional<VelocityCommand>& leader_velocity,
                                       const ControllerGains& gains, const SingularityParams& singularity) {
  ValidateGains(gains);
  if (!internal::IsUsableDistance(state.separation, singularity)) {
    return std::isnan(state.separation) ? internal::Invalid() : internal::Singular();
  }
  double p_separation = gains.k1 * (desired.separation - state.separation);
  if (gains.closing_deceleration > 0.0 && state.separation > desired.separation) {
    p_separation = std::max(p_separation, -ClosingSpeedBound(state.separation - desired.separation,
                                                              gains.closing_deceleration, gains.closing_delay));
  }
  p_separation += desired.separation_rate;
  const double p_bearing =
      gains.k2 * RejoinBearingWeight(state.separation, desired.separation, gains.rejoin_fraction) *
          WrapAngle(desired.bearing - state.bearing) +
      desired.bearing_rate;
  return internal::Finish(
      SolveSeparationBearing(state, p_separation, p_bearing, leader_velocity.value_or(VelocityCommand{}), gains.d),
      1.0);
}

}  // namespace omniform::controllers
