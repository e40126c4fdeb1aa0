#include "omniform/estimators/estimator_config_adapters.h"

#include <algorithm>
#include <set>
#include <stdexcept>
#include <string>

#include "omniform/controllers/config_adapters.h"

namespace omniform::estimators {

LeaderEkfParams LeaderEkfParamsFromConfig(const config::LeaderObserverConfig& observer) {
  LeaderEkfParams params;
  params.leader_acceleration_sigma = observer.leader_acceleration_sigma;
  params.leader_angular_acceleration_sigma = observer.leader_angular_acceleration_sigma;
  params.follower_speed_sigma = observer.follower_speed_sigma;
  params.follower_turn_rate_sigma = observer.follower_turn_rate_sigma;
  params.gate_chi_square = observer.gate_chi_square;
  params.max_consecutive_rejections = observer.max_consecutive_rejections;
  params.lost_after = observer.lost_after;
  return params;
}

TeamLocalizerParams TeamLocalizerParamsFromConfig(const config::TeamLocalizerConfig& localizer) {
  TeamLocalizerParams params;
  params.min_interior_angle = localizer.min_interior_angle;
  params.angle_hysteresis = localizer.angle_hysteresis;
  params.visibility_dwell = localizer.visibility_dwell;
  return params;
}

std::vector<int> LeadersOf(const config::ScenarioConfig& scenario, int follower) {
  std::set<int> leaders;
  for (const config::FormationConfig& formation : scenario.formations.shapes) {
    for (const config::EdgeConfig& edge : formation.edges) {
      if (edge.to == follower) leaders.insert(edge.from);
    }
  }
  return {leaders.begin(), leaders.end()};
}

LeaderObserverParams LeaderObserverParamsFromConfig(const config::ScenarioConfig& scenario, int follower) {
  const bool exists = std::any_of(scenario.robots.begin(), scenario.robots.end(),
                                  [follower](const config::RobotConfig& robot) { return robot.id == follower; });
  if (!exists) {
    throw std::invalid_argument("leader observer: robot " + std::to_string(follower) + " is not in scenario '" +
                                scenario.name + "'");
  }
  LeaderObserverParams params;
  params.follower = follower;
  params.leaders = LeadersOf(scenario, follower);
  if (params.leaders.empty()) {
    throw std::invalid_argument("leader observer: robot " + std::to_string(follower) +
                                " has no leader in any formation of scenario '" + scenario.name + "'");
  }
  params.ekf = LeaderEkfParamsFromConfig(scenario.estimators.leader_observer);
  params.stale_input_age = scenario.estimators.stale_input_age;
  params.stall_period = scenario.run.control_period;
  params.use_leader_detections = scenario.estimators.leader_observer.use_leader_detections;
  params.use_leader_commands = scenario.estimators.leader_observer.use_leader_commands;
  params.compensate_truck_lag = scenario.estimators.leader_observer.compensate_truck_lag;
  params.leader_command_speed_sigma = scenario.estimators.leader_observer.leader_command_speed_sigma;
  params.leader_command_turn_rate_sigma = scenario.estimators.leader_observer.leader_command_turn_rate_sigma;
  // The follower's own truck drives the EKF's input (leader_observer.h); the
  // leaders' trucks bound what the EKF may believe of them (leader_ekf.h):
  // the fastest and most agile of them, when several.
  params.follower_truck = controllers::TruckLimitsFromConfig(scenario.Robot(follower).truck);
  // The fault hypothesis's bound (leader_ekf.h): anything the follower's
  // truck can do at all, its top speed and its top turn rate.
  const bool fault = scenario.estimators.leader_observer.follower_fault_hypothesis;
  params.ekf.follower_fault_speed = fault ? params.follower_truck->max_speed : 0.0;
  params.ekf.follower_fault_turn_rate =
      fault ? params.follower_truck->max_speed * params.follower_truck->MaxCurvature() : 0.0;
  double max_speed = 0.0, max_curvature = 0.0;
  for (int leader : params.leaders) {
    const controllers::TruckLimits limits = controllers::TruckLimitsFromConfig(scenario.Robot(leader).truck);
    params.leader_trucks.push_back(limits);  // the drive model of its commands (use_leader_commands)
    params.leader_grasp_offsets.push_back(controllers::GraspSpeedOffsetFromConfig(scenario, leader));
    max_speed = std::max(max_speed, limits.max_speed);
    max_curvature = std::max(max_curvature, limits.MaxCurvature());
  }
  params.ekf.max_leader_speed = max_speed;
  params.ekf.max_leader_curvature = max_curvature;
  params.ekf.max_leader_turn_rate = max_speed * max_curvature + params.ekf.turn_rate_margin;
  return params;
}

TeamLocalizerAgentParams TeamLocalizerAgentParamsFromConfig(const config::ScenarioConfig& scenario) {
  const int n = static_cast<int>(scenario.robots.size());
  if (n < 2 || n > kMaxTeamSize) {
    throw std::invalid_argument("team localizer: scenario '" + scenario.name + "' has " + std::to_string(n) +
                                " robots; expected 2 … " + std::to_string(kMaxTeamSize));
  }
  TeamLocalizerAgentParams params;
  params.num_robots = n;
  params.localizer = TeamLocalizerParamsFromConfig(scenario.estimators.team_localizer);
  params.wait = scenario.estimators.team_localizer.wait;
  params.stale_input_age = scenario.estimators.stale_input_age;
  return params;
}

}  // namespace omniform::estimators
