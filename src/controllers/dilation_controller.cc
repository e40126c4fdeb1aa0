#include "omniform/controllers/dilation_controller.h"

#include <cmath>

#include "control_output.h"
#include "omniform/controllers/decoupling_block.h"
#include "omniform/controllers/separation_bearing_controller.h"

namespace omniform::controllers {

ControlOutput DilationFollowerControl(const SeparationBearingState& edge13, const SeparationBearingState& edge23,
                                      double desired_bearing13, double desired_bearing23,
                                      const std::optional<VelocityCommand>& leader_velocity,
                                      const VelocityCommand& middle_velocity, const ControllerGains& gains,
                                      const SingularityParams& singularity) {
  ValidateGains(gains);
  if (std::isnan(edge13.separation) || std::isnan(edge23.separation)) return internal::Invalid();
  if (!internal::IsUsableDistance(edge13.separation, singularity) ||
      !internal::IsUsableDistance(edge23.separation, singularity)) {
    return internal::Singular();
  }
  const double gamma13 = edge13.bearing + edge13.relative_heading;
  const double gamma23 = edge23.bearing + edge23.relative_heading;
  // Rows 3–4 times l13, l23; unknowns (v_3, d·ω_3).
  const Block2 normalized{-std::sin(gamma13), std::cos(gamma13), -std::sin(gamma23), std::cos(gamma23)};
  const double condition = ConditionNumber(normalized);
  if (!(condition <= singularity.max_condition_number)) return internal::Singular();

  const VelocityCommand u1 = leader_velocity.value_or(VelocityCommand{});
  const double p13 = gains.k2 * WrapAngle(desired_bearing13 - edge13.bearing);
  const double p23 = gains.k2 * WrapAngle(desired_bearing23 - edge23.bearing);
  const double r0 = edge13.separation * (p13 + u1.omega) - u1.v * std::sin(edge13.bearing);
  const double r1 = edge23.separation * (p23 + middle_velocity.omega) - middle_velocity.v * std::sin(edge23.bearing);
  const Solution2 x = SolveBlock(normalized, r0, r1);
  return internal::Finish({x.x0, x.x1 / gains.d}, condition);
}

TriangleControlOutput DilationControl(const TriangleState& state, const DilationTarget& desired,
                                      const std::optional<VelocityCommand>& leader_velocity,
                                      const ControllerGains& gains, const SingularityParams& singularity) {
  TriangleControlOutput output;
  output.r2 = SeparationBearingControl(state.edge12, {desired.scale, desired.bearing12}, leader_velocity, gains,
                                       singularity);
  // R_2 moves with its command (zero when its block was refused).
  output.r3 = DilationFollowerControl(state.edge13, state.edge23, desired.bearing13, desired.bearing23,
                                      leader_velocity, output.r2.command, gains, singularity);
  return output;
}

}  // namespace omniform::controllers
