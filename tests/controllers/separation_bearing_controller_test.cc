// SB_ijC (eqs. 2–4), the relative-state geometry it is defined on, and
// Theorem 1's internal dynamics on a line and on a circle.
#include "omniform/controllers/separation_bearing_controller.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <vector>

#include "controllers/controller_test_util.h"
#include "omniform/controllers/car_like_model.h"
#include "omniform/controllers/relative_state.h"
#include "omniform/controllers/truck_limits.h"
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
// derivative under the commanded (v, ω) is p1 = k (z^d − z); with a moving
// target (a change of formation) p1 + ż^d, so that e = z^d − z still obeys
// ė = −k e. The worst error over random states, targets and leader
// velocities; the target's rates random when `moving`, else 0.
double WorstOutputRateError(uint64_t seed, bool moving) {
  std::mt19937_64 rng(seed);
  ControllerGains gains{0.7, 1.3, 1.0, 0.12};
  double worst = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Pose leader = RandomPose(rng);
    const Pose follower = RandomPose(rng);
    const SeparationBearingState s = SeparationBearingFromPoses(leader, follower, gains.d);
    if (s.separation < 0.3) continue;
    SeparationBearingTarget desired{Uniform(rng, 0.4, 2.0), Uniform(rng, -kPi, kPi)};
    const VelocityCommand leader_velocity{Uniform(rng, -0.5, 0.8), Uniform(rng, -1.0, 1.0)};
    if (moving) desired.separation_rate = Uniform(rng, -0.3, 0.3), desired.bearing_rate = Uniform(rng, -0.5, 0.5);
    const ControlOutput out = SeparationBearingControl(s, desired, leader_velocity, gains);
    EXPECT_EQ(out.status, ControlStatus::kOk);
    const auto rate = testing::OutputRate([&](const auto& p) { return SeparationBearingOutput(p, gains.d); },
                                          {leader, follower}, {leader_velocity, out.command}, {false, true});
    const double p1 = gains.k1 * (desired.separation - s.separation) + desired.separation_rate;
    const double p2 = gains.k2 * WrapAngle(desired.bearing - s.bearing) + desired.bearing_rate;
    worst = std::max({worst, std::abs(rate[0] - p1), std::abs(rate[1] - p2)});
  }
  return worst;
}

TEST(SeparationBearingControl, OutputRateEqualsAuxiliaryInputAtRandomStates) {
  const double worst = WorstOutputRateError(1, false);
  EXPECT_LT(worst, 1e-6);
  RecordProperty("worst_rate_error", std::to_string(worst));
}

TEST(SeparationBearingControl, OutputRateIsTheAuxiliaryInputPlusTheTargetsRates) {
  EXPECT_LT(WorstOutputRateError(3, true), 1e-6);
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
  // Within 5 % (the issue's bound); RK4 at 10 ms makes the fit exact to ~1e-8.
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
  gains = {};
  gains.rejoin_fraction = -0.1;
  EXPECT_THAT([&] { SeparationBearingControl({1, 0, 0}, {}, std::nullopt, gains); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("ControllerGains.rejoin_fraction")));
  gains = {};
  gains.closing_deceleration = -1.0;
  EXPECT_THAT([&] { SeparationBearingControl({1, 0, 0}, {}, std::nullopt, gains); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("ControllerGains.closing_deceleration")));
  gains = {};
  gains.closing_delay = std::nan("");
  EXPECT_THAT([&] { SeparationBearingControl({1, 0, 0}, {}, std::nullopt, gains); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("ControllerGains.closing_delay")));
}

TEST(SeparationBearingControl, RejoinWeightIsOneNearThePlaceAndFallsAsTheSquareBeyond) {
  EXPECT_EQ(RejoinBearingWeight(0.5, 0.6, 0.0), 1.0);        // s = 0: the paper's constant k2
  EXPECT_EQ(RejoinBearingWeight(0.84, 0.6, 0.4), 1.0);       // |e| = 0.24 = s l^d: still the paper's
  EXPECT_NEAR(RejoinBearingWeight(1.08, 0.6, 0.4), 0.25, 1e-12);  // |e| = 2 s l^d
  EXPECT_NEAR(RejoinBearingWeight(0.12, 0.6, 0.4), 0.25, 1e-12);  // too near counts the same as too far
  EXPECT_NEAR(RejoinBearingWeight(0.84 + 1e-9, 0.6, 0.4), 1.0, 1e-8);  // continuous at the edge
  // Eq. 4's flow with the weight: l at k1, ψ at w k2 — the bearing error
  // still falls (V̇ = −k1 e_l² − w k2 e_ψ²).
  ControllerGains gains{2.0, 1.0, 1.0, 0.1, 0.4};
  const SeparationBearingState state{2.1, 110.0 * kPi / 180, 0.4};
  const SeparationBearingTarget desired{0.6, kPi};
  const VelocityCommand leader{0.4, 0.38};
  const ControlOutput weighted = SeparationBearingControl(state, desired, leader, gains);
  const double w = RejoinBearingWeight(state.separation, desired.separation, gains.rejoin_fraction);
  const VelocityCommand expected =
      SolveSeparationBearing(state, 2.0 * (0.6 - 2.1), w * WrapAngle(kPi - state.bearing), leader, gains.d);
  EXPECT_NEAR(weighted.command.v, expected.v, 1e-12);
  EXPECT_NEAR(weighted.command.omega, expected.omega, 1e-12);
  EXPECT_LT(w, 0.1);
}

// The restraint of Fig. 17 on the car-like truck (lag τ 0.15 s, 1 m/s²,
// 30° steering) with the vision's noise: the follower stood 5 s while its
// leader drove 2 m round its circle (0.4 m/s, r 1.05 m) and is released at
// rest, 2.1 m from it and 110° off its bearing. `recovered` is the time until
// every sample of one second has l within 10 % of l^d (the report's
// fault_recovery_s). With the paper's constant k2 the truck spends its speed
// on the bearing; with the rejoin it closes in first and is back within
// 3 s (the truck's own floor, full speed straight at the leader with no
// braking, is 2.65 s).
struct Rejoin {
  double recovered = -1.0;          ///< [s]
  double late_bearing_error = 0.0;  ///< [rad] worst |ψ − ψ^d| over 10–12 s
  double closest = 1e9;             ///< [m] smallest l
};

ControllerGains RejoinGains(double rejoin_fraction, bool braking) {
  ControllerGains gains{2.0, 1.0, 1.0, 0.1, rejoin_fraction};
  if (braking) {
    gains.closing_deceleration = TruckLimits{}.max_acceleration;
    gains.closing_delay = TruckLimits{}.velocity_time_constant + 0.025;  // τ + ΔT/2, as FollowerControl sets them
  }
  return gains;
}

Rejoin RecoveryAfterRestraint(const ControllerGains& gains, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  constexpr double kDt = 0.05, kRadius = 1.05, kSpeed = 0.4, kHold = 1.0;
  const VelocityCommand leader_input{kSpeed, kSpeed / kRadius};
  TruckLimits limits;  // 0.33 m wheelbase, 30°, 1 m/s, 1 m/s², τ 0.15 s
  const SeparationBearingTarget desired{0.6, kPi};
  // Where the follower stood: 0.6 m behind the leader of 5 s before.
  const double restrained_at = -5.0 * kSpeed / kRadius;
  const Pose leader_then{kRadius * std::sin(restrained_at), kRadius * (1 - std::cos(restrained_at)), restrained_at};
  CarLikeTruck follower(limits, FollowerPoseFromSeparationBearing(leader_then, {0.6, kPi, 0.0}, gains.d));
  CarLikeTruck leader(limits, {0, 0, 0}, kSpeed);
  double previous_v = 0.0, inside_since = -1.0;
  Rejoin out;
  for (int k = 0; k * kDt <= 12.0; ++k) {
    const double t = k * kDt;
    const SeparationBearingState truth = SeparationBearingFromPoses(leader.pose(), follower.pose(), gains.d);
    out.closest = std::min(out.closest, truth.separation);
    if (std::abs(truth.separation - 0.6) <= 0.06) {
      if (inside_since < 0) inside_since = t;
      if (out.recovered < 0 && t - inside_since >= kHold - 1e-9) out.recovered = inside_since;
    } else {
      inside_since = -1.0;
    }
    if (t >= 10.0) out.late_bearing_error = std::max(out.late_bearing_error, std::abs(WrapAngle(truth.bearing - kPi)));
    // The follower's view with the detector's noise (0.5 % of the range,
    // 0.1° of bearing, 1° of relative heading) and its leader's velocity
    // to 3 %, as the EKF gives them (§V-A).
    SeparationBearingState seen = truth;
    seen.separation *= 1.0 + 0.005 * normal(rng);
    seen.bearing += 0.1 * kPi / 180 * normal(rng);
    seen.relative_heading += kPi / 180 * normal(rng);
    const VelocityCommand estimate{kSpeed * (1 + 0.03 * normal(rng)), leader_input.omega * (1 + 0.03 * normal(rng))};
    const ControlOutput law = SeparationBearingControl(seen, desired, estimate, gains);
    const VelocityCommand command = SaturateCommand(law.command, limits, previous_v, kDt).command;
    previous_v = command.v;
    leader.Step(leader_input, kDt);
    follower.Step(command, kDt);
  }
  return out;
}

TEST(SeparationBearingControl, RejoinBringsARestrainedFollowerBackWithinThreeSeconds) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Rejoin paper = RecoveryAfterRestraint(RejoinGains(0.0, false), seed);
    const Rejoin rejoin = RecoveryAfterRestraint(RejoinGains(0.4, true), seed);
    EXPECT_GT(rejoin.recovered, 0.0) << "seed " << seed;
    EXPECT_LE(rejoin.recovered, 3.0) << "seed " << seed;
    EXPECT_GT(paper.recovered, rejoin.recovered + 0.3) << "seed " << seed;  // the constant k2 is measurably slower
    // And the bearing is not given up: within 5° of ψ^d by 10 s.
    EXPECT_LT(rejoin.late_bearing_error, 5.0 * kPi / 180) << "seed " << seed;
  }
}

// Closing at full speed, eq. 4's exponential approach brakes later than the
// truck can: at k1 = 2 it starts to slow 0.5 m out, while from 1 m/s the
// truck needs 0.5 m at 1 m/s² plus 0.15 m of lag. A follower rejoining at
// full speed a leader that has stopped (the vision's noise on the view) runs
// below 90 % of l^d without the braking bound, and stops inside the band
// with it.
double ClosestOnAFullSpeedApproach(const ControllerGains& gains, unsigned seed, double* final_separation = nullptr) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  constexpr double kDt = 0.05;
  const TruckLimits limits;
  const SeparationBearingTarget desired{0.6, kPi};
  CarLikeTruck leader(limits, {0, 0, 0});
  CarLikeTruck follower(limits, FollowerPoseFromSeparationBearing(leader.pose(), {2.0, kPi, 0.0}, gains.d),
                        limits.max_speed);
  double previous_v = limits.max_speed, closest = 1e9;
  for (int k = 0; k * kDt <= 6.0; ++k) {
    const SeparationBearingState truth = SeparationBearingFromPoses(leader.pose(), follower.pose(), gains.d);
    closest = std::min(closest, truth.separation);
    SeparationBearingState seen = truth;
    seen.separation *= 1.0 + 0.005 * normal(rng);
    seen.bearing += 0.1 * kPi / 180 * normal(rng);
    seen.relative_heading += kPi / 180 * normal(rng);
    const ControlOutput law = SeparationBearingControl(seen, desired, VelocityCommand{}, gains);
    const VelocityCommand command = SaturateCommand(law.command, limits, previous_v, kDt).command;
    previous_v = command.v;
    follower.Step(command, kDt);
  }
  if (final_separation != nullptr) {
    *final_separation = SeparationBearingFromPoses(leader.pose(), follower.pose(), gains.d).separation;
  }
  return closest;
}

TEST(SeparationBearingControl, RejoinBrakesInTimeToStopAboveTheBand) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    EXPECT_LT(ClosestOnAFullSpeedApproach(RejoinGains(0.4, false), seed), 0.9 * 0.6) << "seed " << seed;
    double final_separation = 0;
    EXPECT_GE(ClosestOnAFullSpeedApproach(RejoinGains(0.4, true), seed, &final_separation), 0.9 * 0.6)
        << "seed " << seed;
    EXPECT_NEAR(final_separation, 0.6, 0.06) << "seed " << seed;  // and it does get there
  }
  // The paper's law alone (no rejoin, no bound) overshoots the same way.
  EXPECT_LT(ClosestOnAFullSpeedApproach(RejoinGains(0.0, false), 1), 0.9 * 0.6);
}

TEST(SeparationBearingControl, ClosingSpeedBoundStopsWithinTheDistanceLeft) {
  EXPECT_EQ(ClosingSpeedBound(0.0, 1.0, 0.2), 0.0);
  EXPECT_EQ(ClosingSpeedBound(-0.1, 1.0, 0.2), 0.0);
  EXPECT_NEAR(ClosingSpeedBound(0.5, 1.0, 0.0), 1.0, 1e-12);  // v²/2a = 0.5 m from 1 m/s
  for (double distance : {0.05, 0.3, 1.2}) {
    const double c = ClosingSpeedBound(distance, 1.0, 0.2);
    EXPECT_NEAR(c * c / 2.0 + 0.2 * c, distance, 1e-12);  // τ' at c, then braking at a
    EXPECT_LT(c, ClosingSpeedBound(distance, 1.0, 0.0));  // a delay costs speed
  }
  // The bound enters eq. 3 only beyond l^d and above eq. 4's rate: at 0.1 m
  // too far, k1 e_l = −0.2 m/s is slower than c(0.1) ≈ 0.31 m/s.
  const ControllerGains braked = RejoinGains(0.4, true), plain = RejoinGains(0.4, false);
  const SeparationBearingState near{0.7, 3.0, 0.1}, far{2.0, 3.0, 0.1}, close{0.4, 3.0, 0.1};
  const SeparationBearingTarget desired{0.6, kPi};
  const VelocityCommand leader{0.4, 0.38};
  for (const SeparationBearingState& state : {near, close}) {
    const VelocityCommand a = SeparationBearingControl(state, desired, leader, braked).command;
    const VelocityCommand b = SeparationBearingControl(state, desired, leader, plain).command;
    EXPECT_EQ(a.v, b.v);
    EXPECT_EQ(a.omega, b.omega);
  }
  const double w = RejoinBearingWeight(far.separation, 0.6, 0.4);
  const VelocityCommand bounded = SeparationBearingControl(far, desired, leader, braked).command;
  const VelocityCommand expected = SolveSeparationBearing(
      far, -ClosingSpeedBound(1.4, braked.closing_deceleration, braked.closing_delay),
      w * WrapAngle(kPi - far.bearing), leader, braked.d);
  EXPECT_NEAR(bounded.v, expected.v, 1e-12);
  EXPECT_NEAR(bounded.omega, expected.omega, 1e-12);
}

// An in-line chain of SB_(k-1)kC followers (eqs. 2–3) on car-like trucks
// (car_like_model.h: lag, acceleration and curvature limits, every command
// saturated as the follower control does), each fed its leader's true
// velocity. R1 weaves across its line, y1 = a sin Ωt at speed v.
//
// Eq. 3 cancels F1 exactly, the leader's turn rate ω_i included, so P_j
// tracks the place l behind its leader in the leader's frame; that place
// swings sideways with the leader's heading, y_i − l sin θ_i with
// θ_i ≈ (a Ω / v) cos Ωt, a weave sqrt(1 + (l Ω / v)²) times the leader's
// — larger at every frequency, so it grows down the chain. Fed v_i only
// (gains.feed_forward_turn_rate false), the bearing follows at the rate k2,
// and the weave passes on scaled by sqrt(1 + (l Ω / v)²) · k2 / sqrt(Ω² + k2²),
// at most 1 when k2 ≤ v / l (docs/DESIGN.md "Controllers").

struct Weave {
  std::vector<double> amplitude;  ///< per robot (index 0 = R1): half the peak-to-peak y over the last periods
};

// R1 and `followers` trucks 1 m apart on the x axis; SB_(k-1)kC at
// (1 m, π), gains k1 = k2 = `gain`; 20 Hz, zero-order hold.
Weave RunChain(int followers, double gain, bool feed_forward_turn_rate) {
  const TruckLimits limits;  // Clodbuster-like: 30° steering, τ = 0.15 s, 1 m/s²
  const double v = 0.3, a = 0.05, omega_weave = 0.5, l = 1.0, dt = 0.05;
  ControllerGains gains;
  gains.k1 = gains.k2 = gain;
  gains.d = 0.1;
  const SeparationBearingTarget target{l, kPi};
  std::vector<CarLikeTruck> trucks;
  // R1 enters its weave tangent to it: heading a Ω / v at t = 0.
  trucks.emplace_back(limits, Pose{0.0, 0.0, std::atan(a * omega_weave / v)}, v);
  for (int k = 1; k <= followers; ++k) trucks.emplace_back(limits, Pose{-k * l - gains.d, 0.0, 0.0}, v);
  std::vector<std::optional<double>> previous_v(trucks.size());
  const double period = 2.0 * kPi / omega_weave;
  const double duration = 12.0 * period, measure_from = 8.0 * period;
  std::vector<double> low(trucks.size(), 1e9), high(trucks.size(), -1e9);
  for (double t = 0.0; t < duration; t += dt) {
    std::vector<VelocityCommand> command(trucks.size());
    // R1: y = a sin Ωt at speed v, θ = atan(ẏ / v), ω = θ̇.
    const double slope = a * omega_weave * std::cos(omega_weave * t) / v;
    const double slope_rate = -a * omega_weave * omega_weave * std::sin(omega_weave * t) / v;
    command[0] = {v * std::sqrt(1.0 + slope * slope), slope_rate / (1.0 + slope * slope)};
    for (size_t k = 1; k < trucks.size(); ++k) {
      const CarLikeTruck& leader = trucks[k - 1];
      const VelocityCommand leader_velocity{leader.speed(),
                                            feed_forward_turn_rate ? leader.angular_velocity() : 0.0};
      const ControlOutput out = SeparationBearingControl(
          SeparationBearingFromPoses(leader.pose(), trucks[k].pose(), gains.d), target, leader_velocity, gains);
      EXPECT_EQ(out.status, ControlStatus::kOk);
      const SaturationReport saturated = SaturateCommand(out.command, limits, previous_v[k], dt);
      previous_v[k] = saturated.command.v;
      command[k] = saturated.command;
    }
    for (size_t k = 0; k < trucks.size(); ++k) trucks[k].Step(command[k], dt);
    if (t >= measure_from) {
      for (size_t k = 0; k < trucks.size(); ++k) {
        low[k] = std::min(low[k], trucks[k].pose().y);
        high[k] = std::max(high[k], trucks[k].pose().y);
      }
    }
  }
  Weave weave;
  for (size_t k = 0; k < trucks.size(); ++k) weave.amplitude.push_back(0.5 * (high[k] - low[k]));
  return weave;
}

TEST(SeparationBearingChain, TurnRateFedForwardMakesTheWeaveGrowDownTheChain) {
  const Weave weave = RunChain(6, 0.2, /*feed_forward_turn_rate=*/true);
  for (size_t k = 0; k < weave.amplitude.size(); ++k) std::printf("with w_i: R%zu weave %.4f m\n", k + 1, weave.amplitude[k]);
  // Per link sqrt(1 + (l Ω / v)²) = 1.94 for exact tracking; the trucks'
  // curvature limit caps it. At least doubled by R7.
  EXPECT_GT(weave.amplitude.back(), 2.0 * weave.amplitude.front());
}

TEST(SeparationBearingChain, WithoutTheTurnRateTheWeaveDoesNotGrowWhileK2IsAtMostVOverL) {
  // Per link at most sqrt(1 + (0.5/0.3)²) · k2 / sqrt(0.25 + k2²) at
  // Ω = 0.5: 0.72 for k2 = 0.2, 1 for k2 = v / l = 0.3 (the scale configs').
  for (const double k2 : {0.2, 0.3}) {
    const Weave weave = RunChain(6, k2, /*feed_forward_turn_rate=*/false);
    for (size_t k = 0; k < weave.amplitude.size(); ++k) {
      std::printf("v_i only, k2 %.1f: R%zu weave %.4f m\n", k2, k + 1, weave.amplitude[k]);
    }
    for (size_t k = 1; k < weave.amplitude.size(); ++k) {
      EXPECT_LE(weave.amplitude[k], 1.02 * weave.amplitude[k - 1]) << "k2 " << k2 << ", R" << k + 1;
    }
    EXPECT_LT(weave.amplitude.back(), weave.amplitude.front()) << "k2 " << k2;
  }
}

}  // namespace
}  // namespace omniform::controllers
