// The follower's hybrid controller in closed loop on exact kinematics:
// Remark 6 (random initial poses reach the triangle) and the mode logic.
#include "omniform/formation/follower_control.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "omniform/config/scenario_config.h"
#include "omniform/controllers/car_like_model.h"
#include "omniform/controllers/config_adapters.h"
#include "omniform/controllers/relative_state.h"

namespace omniform::formation {
namespace {

constexpr double kPi = 3.14159265358979323846;

double Wrap(double a) { return std::remainder(a, 2 * kPi); }

config::ScenarioConfig Paper() {
  return config::LoadScenarioConfig(std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml");
}

// What follower `me` would estimate of `leader`, exactly.
LeaderView ExactView(int id, const controllers::CarLikeTruck& leader, const controllers::CarLikeTruck& me) {
  const controllers::Pose& l = leader.pose();
  const controllers::Pose& f = me.pose();
  const double dx = l.x - f.x, dy = l.y - f.y;
  LeaderView view;
  view.leader = id;
  view.usable = true;
  view.range = std::hypot(dx, dy);
  view.bearing = Wrap(std::atan2(dy, dx) - f.theta);
  view.relative_heading = Wrap(l.theta - f.theta);
  view.v = leader.speed();
  view.omega = leader.angular_velocity();
  view.velocity_valid = true;
  return view;
}

struct Outcome {
  bool converged = false;
  std::string mode3;
};

Outcome RunTriangle(const config::ScenarioConfig& scenario, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> offset(-0.5, 0.5), heading(-kPi / 3, kPi / 3);
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), scenario.gains.d);
  std::vector<controllers::CarLikeTruck> trucks;
  for (int r = 1; r <= 3; ++r) {
    const Eigen::Vector2d slot = triangle.ShapeVector(r);
    controllers::Pose start{slot.x(), slot.y(), 0.0};
    if (r > 1) start = {slot.x() + offset(rng), slot.y() + offset(rng), heading(rng)};
    trucks.emplace_back(controllers::TruckLimitsFromConfig(scenario.Robot(r).truck), start);
  }
  FollowerControl two(2, scenario, triangle), three(3, scenario, triangle);
  const double dt = scenario.run.control_period;
  Outcome outcome;
  for (int k = 0; k * dt < 30.0; ++k) {
    const double t = k * dt;
    FollowerInputs in2{t, {ExactView(1, trucks[0], trucks[1])}, {}};
    FollowerInputs in3{t, {ExactView(1, trucks[0], trucks[2]), ExactView(2, trucks[1], trucks[2])}, {}};
    const FollowerStep s2 = two.Step(in2);
    const FollowerStep s3 = three.Step(in3);
    outcome.mode3 = s3.mode;
    trucks[0].Step({0.3, 0.0}, dt);  // R1 on a line at 0.3 m/s (Theorem 1's V_min > 0)
    trucks[1].Step(s2.command, dt);
    trucks[2].Step(s3.command, dt);
  }
  const double d = scenario.gains.d;
  bool ok = true;
  for (const auto& [i, j] : {std::pair{1, 2}, {1, 3}, {2, 3}}) {
    const auto state = controllers::SeparationBearingFromPoses(trucks[static_cast<size_t>(i - 1)].pose(),
                                                               trucks[static_cast<size_t>(j - 1)].pose(), d);
    const SeparationBearing want = triangle.Desired(i, j);
    ok = ok && std::abs(state.separation - want.separation) < 0.05 &&
         std::abs(Wrap(state.bearing - want.bearing)) < 5 * kPi / 180;
  }
  outcome.converged = ok;
  return outcome;
}

TEST(FollowerControl, Remark6RandomInitialPosesReachTheTriangle) {
  const config::ScenarioConfig scenario = Paper();
  int reached = 0;
  int in_ssc = 0;
  for (uint64_t seed = 0; seed < 100; ++seed) {
    const Outcome outcome = RunTriangle(scenario, seed);
    reached += outcome.converged;
    in_ssc += outcome.mode3 == "S13S23C";
  }
  EXPECT_GE(reached, 95) << "of 100 seeds";
  EXPECT_GE(in_ssc, 95);
}

TEST(FollowerControl, SwitchesToAutonNavigAndBackAndRecordsTheGuard) {
  const config::ScenarioConfig scenario = Paper();
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), scenario.gains.d);
  FollowerControl two(2, scenario, triangle);
  LeaderView near{1, true, 1.0, kPi - 0.5, 0.0, 0.3, 0.0, true};
  FollowerStep step = two.Step({0.0, {near}, {}});
  EXPECT_EQ("SB12C", step.mode);
  ASSERT_FALSE(step.transitions.empty());
  EXPECT_EQ("to_SBC", step.transitions.back().guard);
  // The leader vanishes: autonomous navigation at once (no dwell on the
  // composite's safety transition), and the truck stops.
  LeaderView gone = near;
  gone.usable = false;
  step = two.Step({0.05, {gone}, {}});
  EXPECT_EQ("AutonNavig", step.mode);
  EXPECT_EQ("to_AutonNavig", step.transitions.back().guard);
  EXPECT_EQ(0.0, step.command.v);
  step = two.Step({0.10, {near}, {}});
  EXPECT_EQ("SB12C", step.mode);
}

TEST(FollowerControl, ObstacleWithinDeltaSafeSwitchesToSdoc) {
  const config::ScenarioConfig scenario = Paper();
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), scenario.gains.d);
  FollowerControl two(2, scenario, triangle);
  const LeaderView leader{1, true, 1.0, kPi / 2, 0.0, 0.3, 0.0, true};  // R1 on R2's left
  EXPECT_EQ("SB12C", two.Step({0.0, {leader}, {}}).mode);
  const ObstacleObservation obstacle{true, 0.5, 0.0, false};  // ahead, β1o = π/2 < π
  const FollowerStep step = two.Step({0.05, {leader}, obstacle});
  EXPECT_EQ("SD12oC", step.mode);
  EXPECT_EQ(controllers::ControlStatus::kOk, step.status);
  const ObstacleObservation hit{true, 0.1, 0.0, true};
  EXPECT_EQ("CollisionRecovery", two.Step({0.10, {leader}, hit}).mode);
  // The manoeuvre runs to its end even when the collision flag clears.
  EXPECT_EQ("CollisionRecovery", two.Step({0.5, {leader}, {}}).mode);
  EXPECT_LT(two.Step({0.55, {leader}, {}}).command.v, 0.0);  // backing off
  EXPECT_EQ("SB12C", two.Step({4.0, {leader}, {}}).mode);
}

TEST(FollowerControl, SaturatesToTheTruckAndSaysSo) {
  const config::ScenarioConfig scenario = Paper();
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), scenario.gains.d);
  FollowerControl two(2, scenario, triangle);
  const LeaderView far{1, true, 2.8, 0.0, 0.0, 0.9, 0.0, true};  // far ahead and fast
  const FollowerStep step = two.Step({0.0, {far}, {}});
  EXPECT_TRUE(step.saturation.Any());
  EXPECT_LE(std::abs(step.command.v), scenario.Robot(2).truck.max_speed + 1e-12);
  EXPECT_THROW(FollowerControl(1, scenario, triangle), std::invalid_argument);
}

}  // namespace
}  // namespace omniform::formation
