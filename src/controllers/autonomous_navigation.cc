#include "omniform/controllers/autonomous_navigation.h"

namespace omniform::controllers {

VelocityCommand NavigateAutonomously(const std::optional<BodyPoint>& goal, const ObstacleReading& obstacle,
                                     const AutonomousNavigationParams& params) {
  ValidateObstacleAvoiderParams(params.avoider);
  // Computed (and so validated) even without a goal, so that bad parameters
  // are reported on the first call, not the first time a goal is known.
  const VelocityCommand pursuit = PursueTarget(goal.value_or(BodyPoint{}), params.pursuit);
  if (!goal) return {};
  return AvoidObstacle(pursuit, obstacle, params.avoider);
}

}  // namespace omniform::controllers
