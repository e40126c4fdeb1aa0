// The `estimators` config section and its adapters: defaults equal the
// cores' defaults, keys are read with their units, mistakes name the key,
// and the agents' parameters come out of a scenario.
#include "omniform/config/estimator_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "omniform/config/scenario_config.h"
#include "omniform/estimators/angles.h"
#include "omniform/estimators/estimator_config_adapters.h"

namespace omniform::estimators {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

constexpr double kDegree = kPi / 180;

// A valid three-robot scenario: SSC triangle and an in-line chain, so that
// robot 3's leaders differ between the formations; `estimators` is appended.
std::string Scenario(const std::string& estimators) {
  return "%YAML:1.0\n"
         "robots:\n  - {id: 1, color: red}\n  - {id: 2, color: green}\n  - {id: 3, color: blue}\n"
         "formations:\n  shapes:\n"
         "    - name: tri\n      shape:\n"
         "        - {robot: 1, x_m: 0, y_m: 0}\n        - {robot: 2, x_m: -1, y_m: 0.5}\n"
         "        - {robot: 3, x_m: -1, y_m: -0.5}\n"
         "      edges:\n        - {from: 1, to: 2, controller: SBC}\n"
         "        - {from: 1, to: 3, controller: SSC}\n        - {from: 2, to: 3, controller: SSC}\n"
         "    - name: line\n      shape:\n"
         "        - {robot: 1, x_m: 0, y_m: 0}\n        - {robot: 2, x_m: -1, y_m: 0}\n"
         "        - {robot: 3, x_m: -2, y_m: 0}\n"
         "      edges:\n        - {from: 1, to: 2, controller: SBC}\n        - {from: 2, to: 3, controller: SBC}\n"
         "leader:\n  segments:\n    - {type: line, length_m: 2, speed_mps: 0.3}\n" +
         estimators;
}

config::ScenarioConfig Load(const std::string& estimators) {
  return config::LoadScenarioConfigFromString(Scenario(estimators), "s.yaml");
}

std::string ErrorOf(const std::string& estimators) {
  try {
    Load(estimators);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "<no ConfigError thrown>";
}

TEST(EstimatorConfig, DefaultsEqualTheCoresDefaults) {
  const config::EstimatorConfig defaults = Load("").estimators;
  const LeaderEkfParams ekf = LeaderEkfParamsFromConfig(defaults.leader_observer);
  const LeaderEkfParams core;
  EXPECT_EQ(ekf.leader_acceleration_sigma, core.leader_acceleration_sigma);
  EXPECT_EQ(ekf.leader_angular_acceleration_sigma, core.leader_angular_acceleration_sigma);
  EXPECT_EQ(ekf.follower_speed_sigma, core.follower_speed_sigma);
  EXPECT_EQ(ekf.follower_turn_rate_sigma, core.follower_turn_rate_sigma);
  EXPECT_EQ(ekf.gate_chi_square, core.gate_chi_square);
  EXPECT_EQ(ekf.max_consecutive_rejections, core.max_consecutive_rejections);
  EXPECT_EQ(ekf.lost_after, core.lost_after);
  const TeamLocalizerParams localizer = TeamLocalizerParamsFromConfig(defaults.team_localizer);
  const TeamLocalizerParams core_localizer;
  EXPECT_EQ(localizer.min_interior_angle, core_localizer.min_interior_angle);
  EXPECT_EQ(localizer.angle_hysteresis, core_localizer.angle_hysteresis);
  EXPECT_EQ(localizer.visibility_dwell, core_localizer.visibility_dwell);
  EXPECT_EQ(defaults.stale_input_age, LeaderObserverParams{}.stale_input_age);
  EXPECT_EQ(defaults.leader_observer.use_leader_commands, LeaderObserverParams{}.use_leader_commands);
  EXPECT_EQ(defaults.leader_observer.compensate_truck_lag, LeaderObserverParams{}.compensate_truck_lag);
  EXPECT_EQ(defaults.leader_observer.leader_command_speed_sigma, LeaderObserverParams{}.leader_command_speed_sigma);
  EXPECT_EQ(defaults.leader_observer.leader_command_turn_rate_sigma,
            LeaderObserverParams{}.leader_command_turn_rate_sigma);
  EXPECT_EQ(defaults.stale_input_age, TeamLocalizerAgentParams{}.stale_input_age);
  EXPECT_EQ(defaults.team_localizer.wait, TeamLocalizerAgentParams{}.wait);
}

TEST(EstimatorConfig, ReadsEveryKeyInItsUnits) {
  const config::EstimatorConfig c = Load(
                                        "estimators:\n"
                                        "  stale_input_age_s: 0.4\n"
                                        "  leader_observer:\n"
                                        "    leader_acceleration_sigma_mps2: 0.2\n"
                                        "    leader_angular_acceleration_sigma_deg_s2: 10\n"
                                        "    follower_speed_sigma_mps: 0.03\n"
                                        "    follower_turn_rate_sigma_deg_s: 2\n"
                                        "    gate_chi_square: 9.21\n"
                                        "    max_consecutive_rejections: 7\n"
                                        "    lost_after_s: 2.5\n"
                                        "  team_localizer:\n"
                                        "    min_interior_angle_deg: 15\n"
                                        "    angle_hysteresis_deg: 5\n"
                                        "    visibility_dwell_frames: 4\n"
                                        "    wait_s: 0.04\n")
                                        .estimators;
  EXPECT_DOUBLE_EQ(c.stale_input_age, 0.4);
  EXPECT_DOUBLE_EQ(c.leader_observer.leader_acceleration_sigma, 0.2);
  EXPECT_DOUBLE_EQ(c.leader_observer.leader_angular_acceleration_sigma, 10 * kDegree);
  EXPECT_DOUBLE_EQ(c.leader_observer.follower_speed_sigma, 0.03);
  EXPECT_DOUBLE_EQ(c.leader_observer.follower_turn_rate_sigma, 2 * kDegree);
  EXPECT_DOUBLE_EQ(c.leader_observer.gate_chi_square, 9.21);
  EXPECT_EQ(c.leader_observer.max_consecutive_rejections, 7);
  EXPECT_DOUBLE_EQ(c.leader_observer.lost_after, 2.5);
  EXPECT_DOUBLE_EQ(c.team_localizer.min_interior_angle, 15 * kDegree);
  EXPECT_DOUBLE_EQ(c.team_localizer.angle_hysteresis, 5 * kDegree);
  EXPECT_EQ(c.team_localizer.visibility_dwell, 4);
  EXPECT_DOUBLE_EQ(c.team_localizer.wait, 0.04);
}

TEST(EstimatorConfig, MistakesNameTheKey) {
  EXPECT_THAT(ErrorOf("estimators:\n  leader_observer: {gate: 3}\n"),
              HasSubstr("s.yaml: estimators.leader_observer.gate: unknown key"));
  EXPECT_THAT(ErrorOf("estimators:\n  stale_input_age_s: 0\n"), HasSubstr("s.yaml: estimators.stale_input_age_s"));
  EXPECT_THAT(ErrorOf("estimators:\n  team_localizer: {min_interior_angle_deg: 70}\n"),
              HasSubstr("estimators.team_localizer.min_interior_angle_deg: expected a number in (0, 60)"));
  EXPECT_THAT(ErrorOf("estimators:\n  team_localizer: {min_interior_angle_deg: 50, angle_hysteresis_deg: 10}\n"),
              HasSubstr("estimators.team_localizer.angle_hysteresis_deg: expected min_interior_angle_deg + "
                        "angle_hysteresis_deg < 60"));
  EXPECT_THAT(ErrorOf("estimators:\n  leader_observer: {max_consecutive_rejections: 0}\n"),
              HasSubstr("estimators.leader_observer.max_consecutive_rejections"));
}

TEST(EstimatorConfig, AgentParametersComeFromTheScenario) {
  const config::ScenarioConfig scenario =
      Load("estimators:\n  stale_input_age_s: 0.3\n  team_localizer: {wait_s: 0.01, min_interior_angle_deg: 12}\n"
           "  leader_observer: {lost_after_s: 2, use_leader_commands: true, compensate_truck_lag: true}\n");
  EXPECT_THAT(LeadersOf(scenario, 3), ElementsAre(1, 2));  // SSC in the triangle, 2 in the line
  EXPECT_THAT(LeadersOf(scenario, 2), ElementsAre(1));
  const LeaderObserverParams observer = LeaderObserverParamsFromConfig(scenario, 3);
  EXPECT_EQ(observer.follower, 3);
  EXPECT_THAT(observer.leaders, ElementsAre(1, 2));
  EXPECT_EQ(observer.stale_input_age, 0.3);
  EXPECT_EQ(observer.stall_period, scenario.run.control_period);
  EXPECT_EQ(observer.ekf.lost_after, 2.0);
  EXPECT_TRUE(observer.use_leader_commands);
  EXPECT_TRUE(observer.compensate_truck_lag);
  EXPECT_NO_THROW(observer.Validate());
  EXPECT_THROW(LeaderObserverParamsFromConfig(scenario, 1), std::invalid_argument);  // the lead robot
  EXPECT_THROW(LeaderObserverParamsFromConfig(scenario, 4), std::invalid_argument);  // no such robot
  const TeamLocalizerAgentParams localizer = TeamLocalizerAgentParamsFromConfig(scenario);
  EXPECT_EQ(localizer.num_robots, 3);
  EXPECT_EQ(localizer.wait, 0.01);
  EXPECT_EQ(localizer.stale_input_age, 0.3);
  EXPECT_DOUBLE_EQ(localizer.localizer.min_interior_angle, 12 * kDegree);
  EXPECT_NO_THROW(localizer.Validate());
}

TEST(EstimatorConfig, TheFollowerFaultBoundIsWhatItsTruckCanDo) {
  // On by default, at the follower's own truck's top speed and turn rate
  // (leader_ekf.h); the default truck gives the core's defaults.
  const LeaderObserverParams on = LeaderObserverParamsFromConfig(Load(""), 2);
  EXPECT_DOUBLE_EQ(on.ekf.follower_fault_speed, on.follower_truck->max_speed);
  EXPECT_DOUBLE_EQ(on.ekf.follower_fault_turn_rate, on.follower_truck->max_speed * on.follower_truck->MaxCurvature());
  EXPECT_NEAR(on.ekf.follower_fault_speed, LeaderEkfParams{}.follower_fault_speed, 1e-9);
  EXPECT_NEAR(on.ekf.follower_fault_turn_rate, LeaderEkfParams{}.follower_fault_turn_rate, 1e-3);
  const LeaderObserverParams off =
      LeaderObserverParamsFromConfig(Load("estimators:\n  leader_observer: {follower_fault_hypothesis: false}\n"), 2);
  EXPECT_EQ(off.ekf.follower_fault_speed, 0.0);
  EXPECT_EQ(off.ekf.follower_fault_turn_rate, 0.0);
  EXPECT_NO_THROW(off.Validate());
  EXPECT_THAT(ErrorOf("estimators:\n  leader_observer: {follower_fault_hypothesis: 3}\n"),
              HasSubstr("estimators.leader_observer.follower_fault_hypothesis"));
}

TEST(EstimatorConfig, TheCommittedScenariosLoadWithEstimatorDefaults) {
  const config::ScenarioConfig c = config::LoadScenarioConfig(OMNIFORM_SOURCE_DIR "/configs/paper_switching.yaml");
  EXPECT_EQ(c.estimators.stale_input_age, config::EstimatorConfig{}.stale_input_age);
  EXPECT_NO_THROW(TeamLocalizerAgentParamsFromConfig(c).Validate());
  for (int robot = 2; robot <= static_cast<int>(c.robots.size()); ++robot) {
    EXPECT_NO_THROW(LeaderObserverParamsFromConfig(c, robot).Validate()) << "robot " << robot;
  }
}

}  // namespace
}  // namespace omniform::estimators
