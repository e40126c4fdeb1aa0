// SB_ijC (eqs. 2–4), the relative-state geometry it is defined on, and
// Theorem 1's internal dynamics on a line and on a circle.
#include "omniform/controllers/separation_bearing_controller.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "controllers/controller_test_util.h"
#include "omniform/controllers/relative_state.h"
#include "omniform/controllers/unicycle_model.h"

namespace omniform::controllers {
namespace {

using testing::kPi;
using testing::RandomPose;
using testing::Uniform;

std::vector<double> SeparationBearingOutput(const std::vector<Pose>& poses, double d) {
  const SeparationBearingState s = SeparationBearingFromPoses(poses[0], poses[1], d);
  return {s.separation, s.bearing};
}

TEST(RelativeState, RoundTripsThroughPoses) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 1000; ++trial) {
    const Pose leader = RandomPose(rng);
    const Pose follower = RandomPose(rng);
    const SeparationBearingState s = SeparationBearingFromPoses(leader, follower, 0.1);
    const Pose back = FollowerPoseFromSeparationBearing(leader, s, 0.1);
    EXPECT_NEAR(back.x, follower.x, 1e-12);
    EXPECT_NEAR(back.y, follower.y, 1e-12);
    EXPECT_NEAR(WrapAngle(back.theta - follower.theta), 0.0, 1e-12);
  }
}

TEST(RelativeState, BearingIsInTheLeadersFrameAndSeparationReachesTheReferencePoint) {
  // Leader at the origin heading +y, so its right is world +x; the
  // follower's reference point P_j = (1, 0) is 1 m to the leader's right.
  const Pose leader{0.0, 0.0, kPi / 2};
  const Pose follower{1.0, -0.1, kPi / 2};  // P_j = (1, 0)
  const SeparationBearingState s = SeparationBearingFromPoses(leader, follower, 0.1);
  EXPECT_NEAR(s.separation, 1.0, 1e-12);
  EXPECT_NEAR(s.bearing, -kPi / 2, 1e-12);  // on the leader's right
  EXPECT_NEAR(s.relative_heading, 0.0, 1e-12);
  EXPECT_NEAR(s.Gamma(), -kPi / 2, 1e-12);
}

TEST(RelativeState, FollowerViewMatchesWorldPoses) {
  std::mt19937_64 rng(8);
  const double d = 0.15;
  for (int trial = 0; trial < 500; ++trial) {
    const Pose leader = RandomPose(rng);
    const Pose follower = RandomPose(rng);
    const double dx = leader.x - follower.x, dy = leader.y - follower.y;
    const double range = std::hypot(dx, dy);
    const double beta = std::atan2(dy, dx) - follower.theta;  // leader in the follower's frame
    const SeparationBearingState view =
        SeparationBearingFromFollowerView(range, beta, leader.theta - follower.theta, d);
    const SeparationBearingState truth = SeparationBearingFromPoses(leader, follower, d);
    EXPECT_NEAR(view.separation, truth.separation, 1e-12);
    EXPECT_NEAR(WrapAngle(view.bearing - truth.bearing), 0.0, 1e-12);
  }
}

// Eq. 4: with exact state and the leader's velocity fed forward, the output
// derivative under the commanded (v, ω) is p1 = k (z^d − z).
TEST(SeparationBearingControl, OutputRateEqualsAuxiliaryInputAtRandomStates) {
  std::mt19937_64 rng(1);
  ControllerGains gains{0.7, 1.3, 1.0, 0.12};
  double worst = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Pose leader = RandomPose(rng);
    const Pose follower = RandomPose(rng);
    const SeparationBearingState s = SeparationBearingFromPoses(leader, follower, gains.d);
    if (s.separation < 0.3) continue;
    const SeparationBearingTarget desired{Uniform(rng, 0.4, 2.0), Uniform(rng, -kPi, kPi)};
    const VelocityCommand leader_velocity{Uniform(rng, -0.5, 0.8), Uniform(rng, -1.0, 1.0)};
    const ControlOutput out = SeparationBearingControl(s, desired, leader_velocity, gains);
    ASSERT_EQ(out.status, ControlStatus::kOk);
    const auto rate = testing::OutputRate([&](const auto& p) { return SeparationBearingOutput(p, gains.d); },
                                          {leader, follower}, {leader_velocity, out.command}, {false, true});
    const double p1 = gains.k1 * (desired.separation - s.separation);
    const double p2 = gains.k2 * WrapAngle(desired.bearing - s.bearing);
    worst = std::max({worst, std::abs(rate[0] - p1), std::abs(rate[1] - p2)});
  }
  EXPECT_LT(worst, 1e-6);
  RecordProperty("worst_rate_error", std::to_string(worst));
}

// Without the leader's velocity the law is pure feedback: ż = p1 + F1, the
// lag the paper sees in Figs. 14–15; with a stationary leader F1 = 0.
TEST(SeparationBearingControl, PureFeedbackLeavesTheLeaderDriftF1) {
  std::mt19937_64 rng(2);
  ControllerGains gains{1.0, 1.0, 1.0, 0.1};
  for (int trial = 0; trial < 500; ++trial) {
    const Pose leader = RandomPose(rng);
    const Pose follower = RandomPose(rng);
    const SeparationBearingState s = SeparationBearingFromPoses(leader, follower, gains.d);
    if (s.separation < 0.3) continue;
    const SeparationBearingTarget desired{1.0, kPi};
    const VelocityCommand leader_velocity{Uniform(rng, 0.1, 0.8), Uniform(rng, -1.0, 1.0)};
    const ControlOutput out = SeparationBearingControl(s, desired, std::nullopt, gains);
    ASSERT_EQ(out.status, ControlStatus::kOk);
    const auto rate = testing::OutputRate([&](const auto& p) { return SeparationBearingOutput(p, gains.d); },
                                          {leader, follower}, {leader_velocity, out.command}, {false, true});
    const double f1 = -leader_velocity.v * std::cos(s.bearing);
    const double f2 = leader_velocity.v * std::sin(s.bearing) / s.separation - leader_velocity.omega;
    EXPECT_NEAR(rate[0], gains.k1 * (desired.separation - s.separation) + f1, 1e-6);
    EXPECT_NEAR(rate[1], gains.k2 * WrapAngle(desired.bearing - s.bearing) + f2, 1e-6);
  }
}

struct ClosedLoopRun {
  std::vector<double> times, separation_error, bearing_error, heading_error;
};

// Leader on g(t) with (v, ω) fed forward, follower under SB_12C, RK4 at dt.
ClosedLoopRun RunLeaderFollower(const Pose& leader_start, const Pose& follower_start, const VelocityCommand& leader,
                                const SeparationBearingTarget& desired, const ControllerGains& gains, double duration,
                                double dt = 0.01) {
  std::vector<Pose> poses{leader_start, follower_start};
  ClosedLoopRun run;
  auto feedback = [&](double, const std::vector<Pose>& at, std::vector<VelocityCommand>& commands) {
    const ControlOutput out =
        SeparationBearingControl(SeparationBearingFromPoses(at[0], at[1], gains.d), desired, leader, gains);
    ASSERT_EQ(out.status, ControlStatus::kOk);
    commands[0] = leader;
    commands[1] = out.command;
  };
  for (int step = 0; step <= static_cast<int>(std::lround(duration / dt)); ++step) {
    const SeparationBearingState s = SeparationBearingFromPoses(poses[0], poses[1], gains.d);
    run.times.push_back(step * dt);
    run.separation_error.push_back(desired.separation - s.separation);
    run.bearing_error.push_back(WrapAngle(desired.bearing - s.bearing));
    run.heading_error.push_back(s.relative_heading);
    StepTeamRk4(poses, feedback, dt);
  }
  return run;
}

// Eq. 4 in closed loop: each output error decays as exp(−k t) at its own gain.
TEST(SeparationBearingControl, ClosedLoopErrorsDecayAtTheGains) {
  const ControllerGains gains{0.8, 1.6, 1.0, 0.1};
  const SeparationBearingTarget desired{0.8, 3.0};
  const ClosedLoopRun run = RunLeaderFollower({0, 0, 0.2}, {-2.0, 0.9, -0.4}, {0.3, 0.05}, desired, gains, 10.0);
  const double k1 = testing::FittedDecayRate(run.times, run.separation_error);
  const double k2 = testing::FittedDecayRate(run.times, run.bearing_error);
  // Within 5 % (the bound); RK4 at 10 ms makes the fit exact to ~1e-8.
  EXPECT_NEAR(k1, gains.k1, 0.05 * gains.k1);
  EXPECT_NEAR(k2, gains.k2, 0.05 * gains.k2);
  RecordProperty("fitted_k1", std::to_string(k1));
  RecordProperty("fitted_k2", std::to_string(k2));
  std::printf("SBC fitted rates: k1 %.6f (gain %.2f), k2 %.6f (gain %.2f)\n", k1, gains.k1, k2, gains.k2);
}

// Theorem 1 / Remark 1: leader on a straight line with v ≥ V_min > 0 and
// |e3(0)| < c1 π: e3 stays bounded and tends to 0.
TEST(SeparationBearingControl, Theorem1HeadingErrorVanishesOnALine) {
  std::mt19937_64 rng(3);
  const ControllerGains gains{1.0, 1.0, 1.0, 0.1};
  for (int seed = 0; seed < 10; ++seed) {
    const SeparationBearingTarget desired{Uniform(rng, 0.5, 1.5), Uniform(rng, 0.6 * kPi, 1.4 * kPi)};
    const Pose leader{0, 0, 0};
    SeparationBearingState start{Uniform(rng, 0.5, 2.0), Uniform(rng, 0.5 * kPi, 1.5 * kPi), Uniform(rng, -0.6, 0.6) * kPi};
    const Pose follower = FollowerPoseFromSeparationBearing(leader, start, gains.d);
    const ClosedLoopRun run = RunLeaderFollower(leader, follower, {Uniform(rng, 0.2, 0.5), 0.0}, desired, gains, 60.0);
    double bound = 0;
    for (double e3 : run.heading_error) bound = std::max(bound, std::abs(e3));
    EXPECT_LT(bound, kPi) << "seed " << seed;                        // bounded, never turned around
    EXPECT_LT(std::abs(run.heading_error.back()), 1e-3) << "seed " << seed;  // → 0 on the line
  }
}

// Theorem 1 / Remark 1: leader on a circle (ω constant): e3 stays bounded
// and settles (paper §VI-B.2: circle of 1.05 m at 0.4 m/s, follower at 0.6 m, 180°).
TEST(SeparationBearingControl, Theorem1HeadingErrorStaysBoundedOnACircle) {
  std::mt19937_64 rng(4);
  const ControllerGains gains{1.0, 1.0, 1.0, 0.1};
  const SeparationBearingTarget desired{0.6, kPi};
  const VelocityCommand leader{0.4, 0.4 / 1.05};
  for (int seed = 0; seed < 10; ++seed) {
    SeparationBearingState start{Uniform(rng, 0.4, 1.5), Uniform(rng, 0.6 * kPi, 1.4 * kPi), Uniform(rng, -0.5, 0.5) * kPi};
    const Pose follower = FollowerPoseFromSeparationBearing({0, 0, 0}, start, gains.d);
    const ClosedLoopRun run = RunLeaderFollower({0, 0, 0}, follower, leader, desired, gains, 60.0);
    double bound = 0, late_min = 1e9, late_max = -1e9;
    for (size_t i = 0; i < run.times.size(); ++i) {
      bound = std::max(bound, std::abs(run.heading_error[i]));
      if (run.times[i] > 40.0) {
        late_min = std::min(late_min, run.heading_error[i]);
        late_max = std::max(late_max, run.heading_error[i]);
      }
    }
    EXPECT_LT(bound, kPi) << "seed " << seed;
    EXPECT_LT(late_max - late_min, 1e-3) << "seed " << seed;  // settled to the circle's constant e3
    EXPECT_LT(std::abs(late_max), kPi / 2) << "seed " << seed;
  }
}

TEST(SeparationBearingControl, SeparationNearZeroIsSingularWithZeroCommand) {
  const ControllerGains gains;
  const SingularityParams singularity;  // min_separation 0.01 m
  const ControlOutput out = SeparationBearingControl({0.005, 1.0, 0.2}, {1.0, kPi}, VelocityCommand{0.3, 0.1}, gains);
  EXPECT_EQ(out.status, ControlStatus::kSingular);
  EXPECT_EQ(out.command.v, 0.0);
  EXPECT_EQ(out.command.omega, 0.0);
  EXPECT_EQ(SeparationBearingControl({0.02, 1.0, 0.2}, {1.0, kPi}, std::nullopt, gains, singularity).status,
            ControlStatus::kOk);
}

TEST(SeparationBearingControl, NonFiniteStateGivesInvalidStatusNotNaN) {
  const ControlOutput out = SeparationBearingControl({std::nan(""), 1.0, 0.2}, {1.0, kPi}, std::nullopt, {});
  EXPECT_EQ(out.status, ControlStatus::kInvalidState);
  EXPECT_EQ(out.command.v, 0.0);
  const ControlOutput bearing_nan = SeparationBearingControl({1.0, std::nan(""), 0.2}, {1.0, kPi}, std::nullopt, {});
  EXPECT_EQ(bearing_nan.status, ControlStatus::kInvalidState);
  EXPECT_FALSE(std::isnan(bearing_nan.command.omega));
}

TEST(SeparationBearingControl, BadGainsThrowNamingTheGain) {
  ControllerGains gains;
  gains.k2 = -1.0;
  EXPECT_THAT([&] { SeparationBearingControl({1, 0, 0}, {}, std::nullopt, gains); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("ControllerGains.k2")));
  gains = {};
  gains.d = 0.0;
  EXPECT_THAT([&] { SeparationBearingControl({1, 0, 0}, {}, std::nullopt, gains); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("ControllerGains.d must be")));
}

}  // namespace
}  // namespace omniform::controllers
