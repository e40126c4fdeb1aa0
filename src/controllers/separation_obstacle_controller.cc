#include "omniform/controllers/separation_obstacle_controller.h"

#include <cmath>

#include "control_output.h"
#include "omniform/controllers/decoupling_block.h"

namespace omniform::controllers {

ControlOutput SeparationObstacleControl(const SeparationBearingState& leader_state,
                                        const ObstacleState& obstacle,
                                        const SeparationObstacleTarget& desired,
                                        const std::optional<VelocityCommand>& leader_velocity,
                                        const ControllerGains& gains, const SingularityParams& singularity) {
  ValidateGains(gains);
  if (std::isnan(leader_state.separation) || std::isnan(obstacle.distance)) return internal::Invalid();
  if (!internal::IsUsableDistance(leader_state.separation, singularity) ||
      !internal::IsUsableDistance(obstacle.distance, singularity)) {
    return internal::Singular();
  }
  const double gamma = leader_state.bearing + leader_state.relative_heading;
  const double gamma_o = obstacle.relative_heading;
  // Unknowns (v, d·ω): the block is then already in normalized form.
  const Block2 normalized{std::cos(gamma), std::sin(gamma), std::sin(gamma_o), -std::cos(gamma_o)};
  const double condition = ConditionNumber(normalized);
  if (!(condition <= singularity.max_condition_number)) return internal::Singular();

  const double leader_v = leader_velocity ? leader_velocity->v : 0.0;
  const double r0 = gains.k1 * (desired.separation - leader_state.separation) +
                    leader_v * std::cos(leader_state.bearing);
  const double r1 = gains.ko * (desired.obstacle_distance - obstacle.distance);
  const Solution2 x = SolveBlock(normalized, r0, r1);
  return internal::Finish({x.x0, x.x1 / gains.d}, condition);
}

}  // namespace omniform::controllers
