#pragma once
// The one place where the estimators meet the validated scenario config
// (include/omniform/config/): the cores and agents take plain parameter
// structs and never depend on the YAML reader; these functions convert.
// Units are SI and radians on both sides.

#include <vector>

#include "omniform/config/estimator_config.h"
#include "omniform/config/scenario_config.h"
#include "omniform/estimators/leader_ekf.h"
#include "omniform/estimators/leader_observer.h"
#include "omniform/estimators/team_localizer.h"
#include "omniform/estimators/team_localizer_agent.h"

namespace omniform::estimators {

/// The EKF's process noise, gate and loss time; the rest keep LeaderEkfParams' defaults.
LeaderEkfParams LeaderEkfParamsFromConfig(const config::LeaderObserverConfig& observer);
/// The 10° threshold, its hysteresis and the visibility dwell; the rest keep their defaults.
TeamLocalizerParams TeamLocalizerParamsFromConfig(const config::TeamLocalizerConfig& localizer);

/// Every robot that is a leader of `follower` in some formation of the
/// scenario (the control graph may switch between them), ascending.
std::vector<int> LeadersOf(const config::ScenarioConfig& scenario, int follower);

/// Follower `follower`'s observer: its leaders (LeadersOf), the EKF
/// settings, the stale-input age, and the control period as stall period.
/// Throws std::invalid_argument if `follower` is no robot of the scenario or
/// leads in every formation (has no leader to observe).
LeaderObserverParams LeaderObserverParamsFromConfig(const config::ScenarioConfig& scenario, int follower);

/// The team localizer for all robots of the scenario. Throws
/// std::invalid_argument for a team of fewer than 2 or more than kMaxTeamSize robots.
TeamLocalizerAgentParams TeamLocalizerAgentParamsFromConfig(const config::ScenarioConfig& scenario);

}  // namespace omniform::estimators
