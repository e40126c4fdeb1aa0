// The sideways offset past an obstacle beside the path (formation/pass_clearance.h):
// what it asks for, alone, and in closed loop, where a follower whose track
// runs a few centimetres inside the safety filter's obstacle distance of a
// post (a wedge drifted towards it) passes it. The truck lags its command
// (car_like_model.h), the leader's view and the obstacle reading are noisy
// as the detectors' are, and the safety filter and its hold run as in the
// controller agent.
#include "omniform/formation/pass_clearance.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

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

PassClearanceParams Params() {
  PassClearanceParams p;
  p.clearance = 0.4;
  return p;
}

TEST(PassClearance, OffByDefault) {
  PassClearance pass(PassClearanceParams{});
  for (int k = 0; k < 100; ++k) EXPECT_EQ(0.0, pass.Update(0.05 * k, true, 0.5, 0.1));
}

TEST(PassClearance, MovesAwayFromAPointAheadByWhatIsMissingAtItsRate) {
  PassClearance pass(Params());
  // A point 1 m ahead, 0.25 m to the left of the track: 0.15 m missing, to the right.
  double offset = pass.Update(0.0, true, 1.0, 0.25);
  EXPECT_EQ(0.0, offset);
  offset = pass.Update(0.5, true, 1.0, 0.25);
  EXPECT_NEAR(-0.05, offset, 1e-12);  // 0.1 m/s for 0.5 s
  // The robot follows its place: the point is seen farther left by what was applied.
  for (int k = 11; k <= 100; ++k) offset = pass.Update(0.05 * k, true, 1.0, 0.25 - offset);
  EXPECT_NEAR(-0.15, offset, 1e-9);
  // Mirrored: a point on the right moves the place left.
  PassClearance right(Params());
  double left = 0.0;
  for (int k = 0; k <= 100; ++k) left = right.Update(0.05 * k, true, 0.8, -0.3 - left);
  EXPECT_NEAR(0.1, left, 1e-9);
}

TEST(PassClearance, IgnoresPointsClearOfTheTrackOrOutOfReach) {
  PassClearance pass(Params());
  for (int k = 0; k <= 40; ++k) {
    const double t = 0.05 * k;
    EXPECT_EQ(0.0, pass.Update(t, true, 1.0, 0.45));   // clear already
    EXPECT_EQ(0.0, pass.Update(t, true, 2.0, 0.1));    // beyond the lookahead
    EXPECT_EQ(0.0, pass.Update(t, true, -0.5, 0.1));   // passed
    EXPECT_EQ(0.0, pass.Update(t, false, 0.5, 0.1));   // no reading
    EXPECT_EQ(0.0, pass.Update(t, true, NAN, 0.1));    // a broken one
  }
}

TEST(PassClearance, MovesBackOncePassedAndHoldsThroughALostReading) {
  PassClearance pass(Params());
  double offset = 0.0;
  for (int k = 0; k <= 60; ++k) offset = pass.Update(0.05 * k, true, 0.5, 0.2 - offset);
  EXPECT_NEAR(-0.2, offset, 1e-9);
  // Readings lost for 0.5 s (< hold): the target stays.
  for (int k = 61; k <= 70; ++k) offset = pass.Update(0.05 * k, false, 0, 0);
  EXPECT_NEAR(-0.2, offset, 1e-9);
  // Lost for longer than the hold: back to the formation's own place.
  for (int k = 71; k <= 120; ++k) offset = pass.Update(0.05 * k, false, 0, 0);
  EXPECT_GT(offset, -0.2);
  EXPECT_LT(offset, 0.0);
  for (int k = 121; k <= 200; ++k) offset = pass.Update(0.05 * k, false, 0, 0);
  EXPECT_EQ(0.0, offset);
  // Passed (the point behind P by more than `behind`): back too.
  PassClearance passed(Params());
  offset = 0.0;
  for (int k = 0; k <= 60; ++k) offset = passed.Update(0.05 * k, true, 0.5, 0.2 - offset);
  for (int k = 61; k <= 120; ++k) offset = passed.Update(0.05 * k, true, -0.6, 0.4);
  EXPECT_EQ(0.0, offset);
}

TEST(PassClearance, RefusesBadParameters) {
  for (auto bad : {+[](PassClearanceParams& p) { p.clearance = -0.1; }, +[](PassClearanceParams& p) { p.lookahead = 0; },
                   +[](PassClearanceParams& p) { p.behind = -1; }, +[](PassClearanceParams& p) { p.max_rate = 0; },
                   +[](PassClearanceParams& p) { p.hold = NAN; }}) {
    PassClearanceParams p = Params();
    bad(p);
    EXPECT_THROW(PassClearance{p}, std::invalid_argument);
  }
}

// R1 drives along x at 0.3 m/s; R2 keeps its place 2 m to R1's left (SB12C,
// its leader abeam, as a wedge row's end robot has its inner neighbour), its
// track y = 2. A post of 0.1 m radius stands at (4, 2.36): its boundary
// 0.26 m from P's track, inside the safety filter's 0.3 m and SD_oC's
// δ_safe 0.35 m (the switching of scale_wedge30), and beside the line of
// sight to the leader, so the wake rule does not keep R2 out of SD_oC.
config::ScenarioConfig Scenario(double pass_clearance) {
  return config::LoadScenarioConfigFromString(
      "%YAML:1.0\n"
      "robots:\n"
      "  - {id: 1, color: red}\n"
      "  - {id: 2, color: green, start: {x_m: 0, y_m: 2}}\n"
      "formations:\n"
      "  shapes:\n"
      "    - name: pair\n"
      "      shape:\n"
      "        - {robot: 1, x_m: 0, y_m: 0}\n"
      "        - {robot: 2, x_m: 0, y_m: 2}\n"
      "      edges:\n"
      "        - {from: 1, to: 2, controller: SBC}\n"
      "switching: {r1_m: 2.5, r2_m: 3, delta_safe_m: 0.35, delta_o_m: 0.25, pass_clearance_m: " +
          std::to_string(pass_clearance) +
          "}\n"
          "leader:\n"
          "  segments:\n"
          "    - {type: line, length_m: 10, speed_mps: 0.3}\n"
          "safety: {enabled: true, min_distance_m: 0.6, obstacle_min_distance_m: 0.3, gamma: 1.0}\n",
      "pass.yaml");
}

struct PassResult {
  double final_separation_error = 0;  // |l12 − l12^d| at the end [m]
  double min_clearance = std::numeric_limits<double>::infinity();  // P2 to the post's boundary, truth [m]
  double slowest = std::numeric_limits<double>::infinity();  // R2's lowest speed past the start [m/s]
  int recoveries = 0;     // entries into CollisionRecovery
  int obstacle_modes = 0; // entries into SD_oC
};

PassResult RunPast(double pass_clearance, uint64_t seed) {
  const config::ScenarioConfig scenario = Scenario(pass_clearance);
  const FormationShape shape = FormationShape::FromConfig(*scenario.Formation("pair"), scenario.gains.d);
  FollowerControl two(2, scenario, shape);
  const safety::SafetyFilterParams filter_params = SafetyFilterParamsOf(scenario, 2);
  const safety::SafetyFilter filter(filter_params);
  safety::SafetyHold hold(safety::SafetyHoldParamsFor(scenario.safety.gamma));
  const Eigen::Vector2d post(4.0, 2.36);
  constexpr double kRadius = 0.1;
  controllers::CarLikeTruck truck(filter_params.limits, {0, 2, 0});
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double dt = scenario.run.control_period;
  const double d = scenario.gains.d;
  PassResult result;
  double hold_bearing = std::numeric_limits<double>::quiet_NaN();
  std::string mode;
  const double seconds = 30.0;
  for (int k = 0; k * dt < seconds; ++k) {
    const double t = k * dt;
    const controllers::Pose leader{0.3 * t, 0, 0};
    const Eigen::Vector2d l = safety::testing::BodyPoint(truck.pose(), {leader.x, leader.y});
    LeaderView view;
    view.leader = 1;
    view.usable = true;
    view.range = l.norm() * (1.0 + 0.01 * normal(rng));
    view.bearing = std::remainder(std::atan2(l.y(), l.x()) + 0.3 * kPi / 180 * normal(rng), 2 * kPi);
    view.relative_heading = std::remainder(leader.theta - truck.pose().theta + 1.0 * kPi / 180 * normal(rng), 2 * kPi);
    view.v = 0.3;
    view.omega = 0.0;
    view.velocity_valid = true;
    FollowerInputs inputs;
    inputs.time_s = t;
    inputs.leaders = {view};
    inputs.safety_hold_bearing = hold_bearing;
    // The post's nearest boundary point as the obstacle detector gives it
    // (from the centre; range σ 1 cm, bearing σ 0.5°).
    const Eigen::Vector2d centre = safety::testing::BodyPoint(truck.pose(), post);
    const double range = centre.norm() - kRadius + 0.01 * normal(rng);
    const double bearing = std::atan2(centre.y(), centre.x()) + 0.5 * kPi / 180 * normal(rng);
    inputs.obstacle.valid = range < 2.0;
    inputs.obstacle.distance = range;
    inputs.obstacle.direction = bearing;
    const FollowerStep step = two.Step(inputs);
    if (step.mode == "CollisionRecovery" && mode != "CollisionRecovery") ++result.recoveries;
    if (step.mode.rfind("SD", 0) == 0 && mode.rfind("SD", 0) != 0 && step.mode.find("oC") != std::string::npos) {
      ++result.obstacle_modes;
    }
    mode = step.mode;
    // The filter perceives the same boundary point (from the centre, as the detector gives it).
    const Eigen::Vector2d seen = range * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
    const safety::SafetyReport report =
        filter.Filter(step.command, {{seen, Eigen::Vector2d::Zero(), safety::PerceivedKind::kObstacle, 0}});
    hold_bearing = hold.Update(t, report);
    for (int sub = 0; sub < 5; ++sub) {
      truck.Step(report.command, dt / 5);
      const controllers::Pose& p = truck.pose();
      const Eigen::Vector2d pp(p.x + d * std::cos(p.theta), p.y + d * std::sin(p.theta));
      result.min_clearance = std::min(result.min_clearance, (pp - post).norm() - kRadius);
    }
    const auto state = controllers::SeparationBearingFromPoses(leader, truck.pose(), d);
    const double error = std::abs(state.separation - shape.Desired(1, 2).separation);
    if (t > 3.0) {
      result.slowest = std::min(result.slowest, truck.speed());
    }
    result.final_separation_error = error;
  }
  return result;
}

TEST(PassClearanceLoop, WithoutItTheFollowerStopsAndReversesBesideThePost) {
  for (uint64_t seed : {21u, 22u, 23u, 24u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const PassResult stopped = RunPast(0.0, seed);
    EXPECT_GE(stopped.obstacle_modes, 1);  // SD_oC with the post abeam
    EXPECT_LT(stopped.slowest, 0.0);       // and reversing
  }
}

TEST(PassClearanceLoop, WithItTheFollowerSwervesPastAtItsPace) {
  for (uint64_t seed : {21u, 22u, 23u, 24u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const PassResult passed = RunPast(0.4, seed);
    EXPECT_EQ(0, passed.recoveries);
    EXPECT_EQ(0, passed.obstacle_modes);
    EXPECT_GT(passed.slowest, 0.2);                  // never below 2/3 of the leader's pace
    EXPECT_LT(passed.final_separation_error, 0.04);  // back in its place: 2 % of 2 m
    EXPECT_GE(passed.min_clearance, 0.35);           // P kept outside δ_safe, not only the barrier's 0.3 m
  }
}

}  // namespace
}  // namespace omniform::formation
