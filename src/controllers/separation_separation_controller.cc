#include "omniform/controllers/separation_separation_controller.h"

#include <cmath>

#include "control_output.h"
#include "omniform/controllers/decoupling_block.h"
#include "omniform/controllers/separation_bearing_controller.h"

namespace omniform::controllers {

ControlOutput SeparationSeparationFollowerControl(const SeparationBearingState& edge13,
                                                  const SeparationBearingState& edge23,
                                                  double desired_separation13, double desired_separation23,
                                                  const std::optional<VelocityCommand>& leader_velocity,
                                                  const VelocityCommand& middle_velocity,
                                                  const ControllerGains& gains,
                                                  const SingularityParams& singularity,
                                                  const SeparationRates& desired_rates) {
  ValidateGains(gains);
  if (std::isnan(edge13.separation) || std::isnan(edge23.separation)) return internal::Invalid();
  if (!internal::IsUsableDistance(edge13.separation, singularity) ||
      !internal::IsUsableDistance(edge23.separation, singularity)) {
    return internal::Singular();
  }
  const double gamma13 = edge13.bearing + edge13.relative_heading;
  const double gamma23 = edge23.bearing + edge23.relative_heading;
  // Unknowns (v_3, d·ω_3): rows already have unit norm.
  const Block2 normalized{std::cos(gamma13), std::sin(gamma13), std::cos(gamma23), std::sin(gamma23)};
  const double condition = ConditionNumber(normalized);
  if (!(condition <= singularity.max_condition_number)) return internal::Singular();

  const double leader_v = leader_velocity ? leader_velocity->v : 0.0;
  const double r0 = gains.k1 * (desired_separation13 - edge13.separation) + desired_rates.rate13 +
                    leader_v * std::cos(edge13.bearing);
  const double r1 = gains.k1 * (desired_separation23 - edge23.separation) + desired_rates.rate23 +
                    middle_velocity.v * std::cos(edge23.bearing);
  const Solution2 x = SolveBlock(normalized, r0, r1);
  return internal::Finish({x.x0, x.x1 / gains.d}, condition);
}

TriangleControlOutput SeparationSeparationControl(const TriangleState& state,
                                                  const SeparationSeparationTarget& desired,
                                                  const std::optional<VelocityCommand>& leader_velocity,
                                                  const ControllerGains& gains,
                                                  const SingularityParams& singularity) {
  TriangleControlOutput output;
  output.r2 = SeparationBearingControl(state.edge12, {desired.separation12, desired.bearing12}, leader_velocity,
                                       gains, singularity);
  output.r3 = SeparationSeparationFollowerControl(state.edge13, state.edge23, desired.separation13,
                                                  desired.separation23, leader_velocity, output.r2.command, gains,
                                                  singularity);
  return output;
}

}  // namespace omniform::controllers
