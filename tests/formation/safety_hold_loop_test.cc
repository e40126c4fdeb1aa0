// The safety filter's deadlock and its way out, in closed loop: a follower
// whose way to its place passes a teammate standing there (a truck broken
// down) is held by the barrier (safety/safety_filter.h) with its law asking
// to move, and a car cannot turn in place, so it stands for good; with the
// hold named (safety/safety_hold.h) its hybrid controller backs away from the
// teammate (the collision recovery) and drives round to its place, the
// barrier kept throughout. The truck lags
// its command (car_like_model.h), the follower's view of its leader and the
// teammate's perceived range are noisy as the detector's are.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "omniform/config/scenario_config.h"
#include "omniform/controllers/car_like_model.h"
#include "omniform/controllers/config_adapters.h"
#include "omniform/controllers/relative_state.h"
#include "omniform/formation/controller_agents.h"
#include "omniform/formation/follower_control.h"
#include "omniform/safety/safety_filter.h"
#include "omniform/safety/safety_hold.h"
#include "safety/safety_test_util.h"

namespace omniform::formation {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Wrap(double a) { return std::remainder(a, 2 * kPi); }

// R1 stands at the origin; R2 keeps 2 m behind it (SB12C); R3, on the line
// between them, has broken down: R2's law drives it straight at R3, and the
// barrier holds it there.
config::ScenarioConfig Scenario() {
  return config::LoadScenarioConfigFromString(
      "%YAML:1.0\n"
      "robots:\n"
      "  - {id: 1, color: red}\n"
      "  - {id: 2, color: green, start: {x_m: -5.5}}\n"
      "  - {id: 3, color: blue, start: {x_m: -3.4, y_m: 0.0}}\n"
      "formations:\n"
      "  shapes:\n"
      "    - name: line\n"
      "      shape:\n"
      "        - {robot: 1, x_m: 0, y_m: 0}\n"
      "        - {robot: 2, x_m: -2, y_m: 0}\n"
      "        - {robot: 3, x_m: -4, y_m: 0}\n"
      "      edges:\n"
      "        - {from: 1, to: 2, controller: SBC}\n"
      "        - {from: 2, to: 3, controller: SBC}\n"
      "switching: {r1_m: 6, r2_m: 7}\n"
      "leader:\n"
      "  segments:\n"
      "    - {type: line, length_m: 1, speed_mps: 0.3}\n"
      "safety: {enabled: true, min_distance_m: 0.6, gamma: 1.0}\n",
      "hold.yaml");
}

Eigen::Vector2d Body(const controllers::Pose& pose, const controllers::Pose& world) {
  return safety::testing::BodyPoint(pose, {world.x, world.y});
}

struct LoopResult {
  double separation_error = 0;  // |l12 − 2| at the end [m]
  double bearing_error = 0;     // |ψ12 − ψ12^d| at the end [rad]
  double moved_last_20s = 0;    // [m] R2's centre over the run's last 20 s
  double min_distance = std::numeric_limits<double>::infinity();  // P2 to R3's centre, truth
  int holds = 0;                // holds named
  int recoveries = 0;           // entries into CollisionRecovery for them
};

LoopResult RunBlocked(bool name_holds, uint64_t seed, double seconds) {
  const config::ScenarioConfig scenario = Scenario();
  const FormationShape shape = FormationShape::FromConfig(*scenario.Formation("line"), scenario.gains.d);
  FollowerControl two(2, scenario, shape);
  const safety::SafetyFilterParams filter_params = SafetyFilterParamsOf(scenario, 2);
  const safety::SafetyFilter filter(filter_params);
  safety::SafetyHold hold(safety::SafetyHoldParamsFor(scenario.safety.gamma));
  const controllers::Pose leader{0, 0, 0}, broken{-3.4, 0.0, 0};
  controllers::CarLikeTruck truck(filter_params.limits, {-5.5, 0, 0});
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double dt = scenario.run.control_period;
  const double d = scenario.gains.d;
  LoopResult result;
  double hold_bearing = std::numeric_limits<double>::quiet_NaN();
  controllers::Pose at_last_20s = truck.pose();
  std::string mode;
  for (int k = 0; k * dt < seconds; ++k) {
    const double t = k * dt;
    if (t <= seconds - 20.0) at_last_20s = truck.pose();
    // The leader as the EKF gives it, with the noise the rendered detector
    // and the filter leave (range 3 %, bearing 0.5°, heading 1.5°).
    const Eigen::Vector2d l = Body(truck.pose(), leader);
    LeaderView view;
    view.leader = 1;
    view.usable = true;
    view.range = l.norm() * (1.0 + 0.03 * normal(rng));
    view.bearing = Wrap(std::atan2(l.y(), l.x()) + 0.5 * kPi / 180 * normal(rng));
    view.relative_heading = Wrap(leader.theta - truck.pose().theta + 1.5 * kPi / 180 * normal(rng));
    view.v = 0.0;
    view.omega = 0.0;
    view.velocity_valid = true;
    FollowerInputs inputs;
    inputs.time_s = t;
    inputs.leaders = {view};
    inputs.safety_hold_bearing = hold_bearing;
    const FollowerStep step = two.Step(inputs);
    if (step.mode == "CollisionRecovery" && mode != "CollisionRecovery") {
      EXPECT_EQ("held by the safety filter", step.reason);
      ++result.recoveries;
    }
    mode = step.mode;
    // The broken-down teammate as R2's detector sees it: range σ 2 cm.
    const Eigen::Vector2d b = Body(truck.pose(), broken);
    const double range = b.norm() + 0.02 * normal(rng);
    const double bearing = std::atan2(b.y(), b.x()) + 0.005 * normal(rng);
    const safety::SafetyReport report =
        filter.Filter(step.command, {{range * Eigen::Vector2d(std::cos(bearing), std::sin(bearing)),
                                      Eigen::Vector2d::Zero(), safety::PerceivedKind::kTeammate, 3}});
    hold_bearing = name_holds ? hold.Update(t, report) : std::numeric_limits<double>::quiet_NaN();
    if (std::isfinite(hold_bearing)) ++result.holds;
    for (int sub = 0; sub < 5; ++sub) {
      truck.Step(report.command, dt / 5);
      const controllers::Pose& p = truck.pose();
      result.min_distance = std::min(
          result.min_distance, std::hypot(p.x + d * std::cos(p.theta) - broken.x, p.y + d * std::sin(p.theta) - broken.y));
    }
  }
  const auto state = controllers::SeparationBearingFromPoses(leader, truck.pose(), d);
  const SeparationBearing want = shape.Desired(1, 2);
  result.separation_error = std::abs(state.separation - want.separation);
  result.bearing_error = std::abs(Wrap(state.bearing - want.bearing));
  result.moved_last_20s = std::hypot(truck.pose().x - at_last_20s.x, truck.pose().y - at_last_20s.y);
  return result;
}

TEST(SafetyHoldLoop, WithoutTheHoldNamedTheFollowerStandsBehindTheBrokenDownTeammate) {
  const LoopResult stuck = RunBlocked(false, 1, 60.0);
  EXPECT_GT(stuck.separation_error, 1.0);  // far from its place
  EXPECT_LT(stuck.moved_last_20s, 0.05);   // and standing there
  EXPECT_EQ(0, stuck.recoveries);
  EXPECT_GE(stuck.min_distance, 0.6 - 0.03);  // the barrier held (2 cm range noise, 1 cm beyond)
}

TEST(SafetyHoldLoop, WithItTheFollowerBacksOutAndReachesItsPlace) {
  for (uint64_t seed : {11u, 12u, 13u, 14u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const LoopResult freed = RunBlocked(true, seed, 60.0);
    EXPECT_GE(freed.holds, 1);
    EXPECT_EQ(freed.holds, freed.recoveries);       // every hold named was answered
    EXPECT_LT(freed.separation_error, 0.1);         // 5 % of its 2 m
    EXPECT_LT(freed.bearing_error, 5 * kPi / 180);
    EXPECT_GE(freed.min_distance, 0.6 - 0.03);      // the barrier kept while backing out too
    RecordProperty("holds_seed_" + std::to_string(seed), freed.holds);
  }
}

}  // namespace
}  // namespace omniform::formation
