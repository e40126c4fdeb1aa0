// gains.feed_forward (eqs. 2–3, 20–21): with the leader's velocity fed
// forward the triangle is held exactly while the leader drives a line; with
// v_i = ω_i = 0 in the laws (pure feedback, feed_forward false, or a view
// without a velocity as the team localizer gives) the follower trails at the
// equilibrium of ż = p + F: k1 e_l = v1 cos ψ (eq. 2's F1 = −v1 cos ψ) and
// k2 e_ψ = −v1 sin ψ / l, i.e. farther than desired (§VI-B.2, Fig. 15).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "omniform/config/scenario_config.h"
#include "omniform/controllers/car_like_model.h"
#include "omniform/controllers/config_adapters.h"
#include "omniform/controllers/relative_state.h"
#include "omniform/formation/follower_control.h"

namespace omniform::formation {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kLeaderSpeed = 0.3;  // m/s, §VI

config::ScenarioConfig Paper() {
  return config::LoadScenarioConfig(std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml");
}

LeaderView ExactView(int id, const controllers::CarLikeTruck& leader, const controllers::CarLikeTruck& me,
                     bool with_velocity) {
  const controllers::Pose& l = leader.pose();
  const controllers::Pose& f = me.pose();
  LeaderView view;
  view.leader = id;
  view.usable = true;
  view.range = std::hypot(l.x - f.x, l.y - f.y);
  view.bearing = std::remainder(std::atan2(l.y - f.y, l.x - f.x) - f.theta, 2 * kPi);
  view.relative_heading = std::remainder(l.theta - f.theta, 2 * kPi);
  view.v = with_velocity ? leader.speed() : std::nan("");
  view.omega = with_velocity ? leader.angular_velocity() : std::nan("");
  view.velocity_valid = with_velocity;
  return view;
}

struct Offsets {
  double l12 = 0.0;  ///< mean l12 − l12^d over the last 15 s [m]
  double l13 = 0.0;  ///< mean l13 − l13^d
};

// The triangle of paper_switching.yaml, started in shape at the leader's
// speed; R1 on a straight line at 0.3 m/s for 40 s.
Offsets RunLine(config::ScenarioConfig scenario, bool feed_forward, bool views_with_velocity) {
  scenario.gains.feed_forward = feed_forward;
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), scenario.gains.d);
  std::vector<controllers::CarLikeTruck> trucks;
  for (int r = 1; r <= 3; ++r) {
    const Eigen::Vector2d slot = triangle.ShapeVector(r);
    trucks.emplace_back(controllers::TruckLimitsFromConfig(scenario.Robot(r).truck),
                        controllers::Pose{slot.x(), slot.y(), 0.0}, kLeaderSpeed);
  }
  FollowerControl two(2, scenario, triangle), three(3, scenario, triangle);
  const double dt = scenario.run.control_period, d = scenario.gains.d;
  Offsets sum;
  int samples = 0;
  for (int k = 0; k * dt < 40.0; ++k) {
    const double t = k * dt;
    const LeaderView v12 = ExactView(1, trucks[0], trucks[1], views_with_velocity);
    const LeaderView v13 = ExactView(1, trucks[0], trucks[2], views_with_velocity);
    const LeaderView v23 = ExactView(2, trucks[1], trucks[2], views_with_velocity);
    const FollowerStep s2 = two.Step({t, {v12}, {}});
    const FollowerStep s3 = three.Step({t, {v13, v23}, {}});
    EXPECT_EQ("SB12C", s2.mode);
    EXPECT_EQ("S13S23C", s3.mode);
    if (t >= 25.0) {
      sum.l12 += controllers::SeparationBearingFromFollowerView(v12.range, v12.bearing, v12.relative_heading, d)
                     .separation -
                 triangle.Target(1, 2)->separation;
      sum.l13 += controllers::SeparationBearingFromFollowerView(v13.range, v13.bearing, v13.relative_heading, d)
                     .separation -
                 triangle.Target(1, 3)->separation;
      ++samples;
    }
    trucks[0].Step({kLeaderSpeed, 0.0}, dt);
    trucks[1].Step(s2.command, dt);
    trucks[2].Step(s3.command, dt);
  }
  return {sum.l12 / samples, sum.l13 / samples};
}

// The pure feedback's equilibrium of SB12C for R2 (header comment), by
// fixed-point iteration from the desired (l, ψ).
double PredictedSeparationOffset(const config::ScenarioConfig& scenario) {
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), scenario.gains.d);
  const SeparationBearing desired = *triangle.Target(1, 2);
  double l = desired.separation, psi = desired.bearing;
  for (int i = 0; i < 100; ++i) {
    l = desired.separation - kLeaderSpeed * std::cos(psi) / scenario.gains.k1;
    psi = desired.bearing + kLeaderSpeed * std::sin(psi) / (scenario.gains.k2 * l);
  }
  return l - desired.separation;
}

TEST(FeedForward, WithTheLeadersVelocityTheTriangleIsHeldWhileMoving) {
  const Offsets on = RunLine(Paper(), /*feed_forward=*/true, /*views_with_velocity=*/true);
  EXPECT_NEAR(0.0, on.l12, 0.01);  // 1 % of l^d
  EXPECT_NEAR(0.0, on.l13, 0.01);
}

TEST(FeedForward, OffTheFollowerTrailsFartherThanDesiredAsThePurefeedbackEquilibrium) {
  const config::ScenarioConfig scenario = Paper();
  const double predicted = PredictedSeparationOffset(scenario);
  ASSERT_GT(predicted, 0.2);  // v1 |cos 150°| / k1 = 0.26 m for k1 = 1/s, before the bearing's shift
  const Offsets off = RunLine(scenario, /*feed_forward=*/false, /*views_with_velocity=*/true);
  // The estimate is exact, so what remains is the truck's lag and the
  // 50 ms step: within 2 cm of the equilibrium.
  EXPECT_NEAR(predicted, off.l12, 0.02);
  // R3's l13 row has the same F (−v1 cos ψ13, eq. 20): trailing too.
  EXPECT_GT(off.l13, 0.1);
}

TEST(FeedForward, AViewWithoutVelocityIsPureFeedbackEvenWithFeedForwardOn) {
  // The team localizer's estimates carry no velocity (team_leader_estimates.h).
  const config::ScenarioConfig scenario = Paper();
  const Offsets off = RunLine(scenario, /*feed_forward=*/false, /*views_with_velocity=*/true);
  const Offsets unknown = RunLine(scenario, /*feed_forward=*/true, /*views_with_velocity=*/false);
  EXPECT_NEAR(off.l12, unknown.l12, 1e-9);
  EXPECT_NEAR(off.l13, unknown.l13, 1e-9);
}

// gains.feed_forward_turn_rate false (docs/DESIGN.md "Controllers": an
// in-line chain of SBC followers grows its leaders' weaves when ω_i is fed
// forward): the laws get the leader's v_i and ω_i = 0.
TEST(FeedForward, WithoutTheTurnRateTheLawGetsTheLeadersSpeedOnly) {
  config::ScenarioConfig scenario = Paper();
  const FormationShape triangle = FormationShape::FromConfig(*scenario.Formation("triangle"), scenario.gains.d);
  const controllers::TruckLimits limits = controllers::TruckLimitsFromConfig(scenario.Robot(1).truck);
  const Eigen::Vector2d slot1 = triangle.ShapeVector(1), slot2 = triangle.ShapeVector(2);
  controllers::CarLikeTruck leader(limits, {slot1.x(), slot1.y(), 0.0}, kLeaderSpeed);
  const controllers::CarLikeTruck follower(limits, {slot2.x() - 0.05, slot2.y() + 0.03, 0.1}, kLeaderSpeed);
  leader.Step({kLeaderSpeed, 0.4}, scenario.run.control_period);  // turning: ω_1 ≠ 0
  LeaderView turning = ExactView(1, leader, follower, /*with_velocity=*/true);
  ASSERT_GT(std::abs(turning.omega), 0.1);
  LeaderView straight = turning;
  straight.omega = 0.0;
  const auto requested = [&](bool turn_rate, const LeaderView& view) {
    scenario.gains.feed_forward_turn_rate = turn_rate;
    FollowerControl control(2, scenario, triangle);
    const FollowerStep step = control.Step({0.0, {view}, {}});
    EXPECT_EQ("SB12C", step.mode);
    return step.saturation.requested;
  };
  const controllers::VelocityCommand speed_only = requested(false, turning);
  const controllers::VelocityCommand reference = requested(true, straight);
  EXPECT_DOUBLE_EQ(reference.v, speed_only.v);
  EXPECT_DOUBLE_EQ(reference.omega, speed_only.omega);
  // With it (the paper's eq. 3) ω_1 enters: the same view asks for another turn.
  EXPECT_GT(std::abs(requested(true, turning).omega - speed_only.omega), 0.1);
}

}  // namespace
}  // namespace omniform::formation
