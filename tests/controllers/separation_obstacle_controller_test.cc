// SD_oC (eqs. 12–14) with a disc obstacle: δ is the distance from P_j to the
// disc's boundary, the virtual robot R_o at the nearest boundary point.
#include "omniform/controllers/separation_obstacle_controller.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "controllers/controller_test_util.h"
#include "omniform/controllers/relative_state.h"

namespace omniform::controllers {
namespace {

using testing::kPi;
using testing::RandomPose;
using testing::Uniform;

struct Disc {
  double x, y, radius;
};

// Nearest point of the disc's boundary to the follower's reference point.
void NearestPoint(const Disc& disc, const Pose& follower, double d, double& ox, double& oy) {
  const double px = follower.x + d * std::cos(follower.theta) - disc.x;
  const double py = follower.y + d * std::sin(follower.theta) - disc.y;
  const double r = std::hypot(px, py);
  ox = disc.x + disc.radius * px / r;
  oy = disc.y + disc.radius * py / r;
}

ObstacleState ObstacleOf(const Disc& disc, const Pose& follower, double d) {
  double ox, oy;
  NearestPoint(disc, follower, d, ox, oy);
  return ObstacleStateFromWorldPoint(follower, ox, oy, d);
}

// z = (l, δ) from world poses, δ computed from the disc itself (not from
// ObstacleState) so that the test checks the law's model of δ̇.
std::vector<double> Output(const std::vector<Pose>& poses, const Disc& disc, double d) {
  const double px = poses[1].x + d * std::cos(poses[1].theta);
  const double py = poses[1].y + d * std::sin(poses[1].theta);
  return {SeparationBearingFromPoses(poses[0], poses[1], d).separation,
          std::hypot(px - disc.x, py - disc.y) - disc.radius};
}

TEST(ObstacleState, DistanceIsFromTheReferencePoint) {
  // Follower at the origin heading +x, d = 0.1; a wall point 1 m ahead.
  const ObstacleState s = ObstacleStateFromBodyPoint(1.0, 0.0, 0.1);
  EXPECT_NEAR(s.distance, 0.9, 1e-12);
  // n = (P − O)/δ points backwards (−x) = (sin θ_o, −cos θ_o) ⇒ θ_o = −π/2.
  EXPECT_NEAR(s.relative_heading, -kPi / 2, 1e-12);
}

TEST(SeparationObstacleControl, OutputRateEqualsAuxiliaryInputAtRandomStates) {
  std::mt19937_64 rng(11);
  const ControllerGains gains{0.9, 1.0, 1.4, 0.1};
  const Disc disc{0.5, -0.3, 0.6};
  int tested = 0;
  double worst = 0;
  for (int trial = 0; trial < 5000 && tested < 1000; ++trial) {
    const Pose leader = RandomPose(rng);
    const Pose follower = RandomPose(rng);
    const SeparationBearingState s = SeparationBearingFromPoses(leader, follower, gains.d);
    const ObstacleState o = ObstacleOf(disc, follower, gains.d);
    const double outside = Output({leader, follower}, disc, gains.d)[1];  // < 0: P_j inside the disc
    if (s.separation < 0.3 || outside < 0.1) continue;
    const SeparationObstacleTarget desired{Uniform(rng, 0.5, 2.0), Uniform(rng, 0.3, 0.8)};
    const VelocityCommand leader_velocity{Uniform(rng, -0.5, 0.8), Uniform(rng, -1.0, 1.0)};
    const ControlOutput out = SeparationObstacleControl(s, o, desired, leader_velocity, gains);
    if (out.status != ControlStatus::kOk || out.condition_number > 10) continue;  // near Remark 2
    ++tested;
    const auto rate = testing::OutputRate([&](const auto& p) { return Output(p, disc, gains.d); }, {leader, follower},
                                          {leader_velocity, out.command}, {false, false});
    worst = std::max({worst, std::abs(rate[0] - gains.k1 * (desired.separation - s.separation)),
                      std::abs(rate[1] - gains.ko * (desired.obstacle_distance - o.distance))});
  }
  EXPECT_GE(tested, 500);
  EXPECT_LT(worst, 1e-6);
}

// Eq. 14 in closed loop: leader circling the disc, follower keeping l^d to
// it and δ_o to the disc; l at rate k1, δ at rate ko.
TEST(SeparationObstacleControl, ClosedLoopErrorsDecayAtTheGains) {
  const ControllerGains gains{0.8, 1.0, 1.5, 0.1};
  const Disc disc{0.0, 0.0, 0.5};
  const SeparationObstacleTarget desired{0.8, 0.6};
  const VelocityCommand leader{0.2, 0.2 / 1.6};  // circle of 1.6 m about the disc's centre
  std::vector<Pose> poses{{1.6, 0.0, kPi / 2}, {1.0, -0.6, kPi / 2 + 0.3}};
  std::vector<double> times, e_l, e_delta;
  const double dt = 0.01;
  bool always_ok = true;
  auto feedback = [&](double, const std::vector<Pose>& at, std::vector<VelocityCommand>& commands) {
    const ControlOutput out = SeparationObstacleControl(SeparationBearingFromPoses(at[0], at[1], gains.d),
                                                        ObstacleOf(disc, at[1], gains.d), desired, leader, gains);
    always_ok = always_ok && out.status == ControlStatus::kOk;
    commands[0] = leader;
    commands[1] = out.command;
  };
  for (int step = 0; step <= 1000; ++step) {
    const auto z = Output(poses, disc, gains.d);
    times.push_back(step * dt);
    e_l.push_back(desired.separation - z[0]);
    e_delta.push_back(desired.obstacle_distance - z[1]);
    StepTeamRk4(poses, feedback, dt);
  }
  ASSERT_TRUE(always_ok);
  const double k1 = testing::FittedDecayRate(times, e_l);
  const double ko = testing::FittedDecayRate(times, e_delta);
  EXPECT_NEAR(k1, gains.k1, 0.05 * gains.k1);
  EXPECT_NEAR(ko, gains.ko, 0.05 * gains.ko);
  std::printf("SDoC fitted rates: k1 %.6f (gain %.2f), ko %.6f (gain %.2f)\n", k1, gains.k1, ko, gains.ko);
}

// Remark 2: singular when γ_oj − γ_ij = ±π/2, i.e. O→P_j and O_i→P_j collinear.
TEST(SeparationObstacleControl, CollinearLeaderAndObstacleDirectionsAreSingular) {
  const ControllerGains gains;
  // γ_ij = 0.4; γ_oj = γ_ij + π/2 exactly, then slightly off.
  const SeparationBearingState s{1.0, 0.4, 0.0};
  const ControlOutput singular = SeparationObstacleControl(s, {0.7, 0.4 + kPi / 2}, {}, std::nullopt, gains);
  EXPECT_EQ(singular.status, ControlStatus::kSingular);
  EXPECT_EQ(singular.command.v, 0.0);
  EXPECT_EQ(singular.command.omega, 0.0);
  // cond ≈ 2/|cos(γo − γ)|: 0.01 rad off gives ≈ 200 > 100, 0.05 rad ≈ 40.
  EXPECT_EQ(SeparationObstacleControl(s, {0.7, 0.4 + kPi / 2 + 0.01}, {}, std::nullopt, gains).status,
            ControlStatus::kSingular);
  const ControlOutput near = SeparationObstacleControl(s, {0.7, 0.4 + kPi / 2 + 0.05}, {}, std::nullopt, gains);
  EXPECT_EQ(near.status, ControlStatus::kOk);
  EXPECT_NEAR(near.condition_number, 2.0 / std::sin(0.05), 0.5);
  // δ → 0 (touching): the normal is undefined.
  EXPECT_EQ(SeparationObstacleControl(s, {0.001, 0.0}, {}, std::nullopt, gains).status, ControlStatus::kSingular);
}

}  // namespace
}  // namespace omniform::controllers
