// Robot models (eq. 1; the car-like truck) and the saturation of commands to a truck's limits.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "controllers/controller_test_util.h"
#include "omniform/config/robot_config.h"
#include "omniform/controllers/car_like_model.h"
#include "omniform/controllers/config_adapters.h"
#include "omniform/controllers/truck_limits.h"
#include "omniform/controllers/unicycle_model.h"

namespace omniform::controllers {
namespace {

using testing::kPi;
using testing::Uniform;

TEST(UnicycleModel, ExactStepMatchesFineRk4AndInvertsWithNegativeTime) {
  std::mt19937_64 rng(41);
  for (int trial = 0; trial < 100; ++trial) {
    const Pose start = testing::RandomPose(rng);
    const VelocityCommand u{Uniform(rng, -1, 1), trial % 10 == 0 ? 0.0 : Uniform(rng, -2, 2)};
    const Pose exact = StepUnicycle(start, u, 0.7);
    std::vector<Pose> integrated{start};
    for (int i = 0; i < 700; ++i) {
      StepTeamRk4(integrated, [&](double, const auto&, auto& c) { c[0] = u; }, 0.001);
    }
    // RK4 at 1 ms: global error ~ dt⁴ |ω|⁴ ≈ 1e-11.
    EXPECT_NEAR(exact.x, integrated[0].x, 1e-9);
    EXPECT_NEAR(exact.y, integrated[0].y, 1e-9);
    EXPECT_NEAR(exact.theta, integrated[0].theta, 1e-12);
    const Pose back = StepUnicycle(exact, u, -0.7);
    EXPECT_NEAR(back.x, start.x, 1e-12);
    EXPECT_NEAR(back.y, start.y, 1e-12);
  }
}

// The truck's ODE (x, y, θ, v) integrated by RK4 at 0.1 ms, as an independent
// check of the closed-form step (speed profile and arc).
Pose IntegrateTruckNumerically(const TruckLimits& limits, Pose pose, double& v, const VelocityCommand& command,
                               double duration) {
  const double kappa = CarLikeTruck::CurvatureForCommand(command, limits);
  const double target = std::clamp(command.v, -limits.max_speed, limits.max_speed);
  auto rate = [&](const double s[4], double out[4]) {
    out[0] = s[3] * std::cos(s[2]);
    out[1] = s[3] * std::sin(s[2]);
    out[2] = s[3] * kappa;
    out[3] = std::clamp((target - s[3]) / limits.velocity_time_constant, -limits.max_acceleration,
                        limits.max_acceleration);
  };
  double state[4] = {pose.x, pose.y, pose.theta, v};
  const double dt = 1e-4;
  for (int i = 0; i < static_cast<int>(std::lround(duration / dt)); ++i) {
    double k[4][4], stage[4];
    rate(state, k[0]);
    for (int j = 0; j < 4; ++j) stage[j] = state[j] + 0.5 * dt * k[0][j];
    rate(stage, k[1]);
    for (int j = 0; j < 4; ++j) stage[j] = state[j] + 0.5 * dt * k[1][j];
    rate(stage, k[2]);
    for (int j = 0; j < 4; ++j) stage[j] = state[j] + dt * k[2][j];
    rate(stage, k[3]);
    for (int j = 0; j < 4; ++j) state[j] += dt / 6.0 * (k[0][j] + 2 * k[1][j] + 2 * k[2][j] + k[3][j]);
  }
  v = state[3];
  return {state[0], state[1], state[2]};
}

TEST(CarLikeTruck, ClosedFormStepMatchesNumericalIntegration) {
  TruckLimits limits;  // τ = 0.15 s, a = 1 m/s², L = 0.33 m, φ_max = 30°
  for (const VelocityCommand command : {VelocityCommand{0.8, 0.5}, VelocityCommand{0.1, 0.05},
                                        VelocityCommand{-0.5, 3.0}, VelocityCommand{2.0, -0.4}}) {
    CarLikeTruck truck(limits, {0.5, -0.2, 0.3}, 0.2);
    truck.Step(command, 0.8);
    double v = 0.2;
    const Pose numeric = IntegrateTruckNumerically(limits, {0.5, -0.2, 0.3}, v, command, 0.8);
    // RK4 at 0.1 ms; the kink where the ramp meets the lag costs it ≈ a dt² ≈ 1e-8.
    EXPECT_NEAR(truck.pose().x, numeric.x, 1e-6) << command.v;
    EXPECT_NEAR(truck.pose().y, numeric.y, 1e-6) << command.v;
    EXPECT_NEAR(truck.pose().theta, numeric.theta, 1e-6) << command.v;
    EXPECT_NEAR(truck.speed(), v, 1e-6) << command.v;
  }
}

TEST(CarLikeTruck, FirstOrderLagAndAccelerationLimit) {
  TruckLimits limits;
  // Small step (0.1 m/s: the lag asks for 0.67 m/s² < a_max): v(τ) = 0.1 (1 − e⁻¹).
  CarLikeTruck slow(limits, {}, 0.0);
  slow.Step({0.1, 0.0}, limits.velocity_time_constant);
  EXPECT_NEAR(slow.speed(), 0.1 * (1.0 - std::exp(-1.0)), 1e-12);
  // Large step: the ramp at a_max rules first, v(0.2 s) = 0.2 m/s.
  CarLikeTruck fast(limits, {}, 0.0);
  fast.Step({1.0, 0.0}, 0.2);
  EXPECT_NEAR(fast.speed(), 0.2, 1e-12);
  EXPECT_NEAR(fast.pose().x, 0.5 * 1.0 * 0.2 * 0.2, 1e-12);
  // Speed never exceeds max_speed, however long the command is held.
  CarLikeTruck capped(limits, {}, 0.0);
  capped.Step({5.0, 0.0}, 20.0);
  EXPECT_NEAR(capped.speed(), limits.max_speed, 1e-9);
  EXPECT_LE(capped.speed(), limits.max_speed);
}

TEST(CarLikeTruck, NeverTurnsTighterThanTheMinimumRadius) {
  TruckLimits limits;
  const double r_min = limits.MinTurningRadius();  // 0.33 / tan 30° = 0.5716 m
  CarLikeTruck truck(limits, {0, 0, 0}, 0.3);
  truck.Step({0.3, 10.0}, 0.0);  // steer at once
  EXPECT_NEAR(truck.steering_angle(), limits.max_steering_angle, 1e-12);
  // Drive a lap at constant speed: every point on the circle of radius r_min about (0, r_min).
  for (int i = 0; i < 100; ++i) {
    truck.Step({0.3, 10.0}, 0.1);
    EXPECT_NEAR(std::hypot(truck.pose().x, truck.pose().y - r_min), r_min, 1e-9);
  }
  EXPECT_NEAR(truck.speed() / truck.angular_velocity(), r_min, 1e-9);
  // Told to stop and turn in place, a car centres its wheels.
  truck.Step({0.0, 1.0}, 0.1);
  EXPECT_EQ(truck.curvature(), 0.0);
}

TEST(CarLikeTruck, BadLimitsAndStepsThrowNamingTheField) {
  TruckLimits limits;
  limits.max_steering_angle = 2.0;
  EXPECT_THAT([&] { CarLikeTruck(limits, {}); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("TruckLimits.max_steering_angle")));
  CarLikeTruck truck(TruckLimits{}, {});
  EXPECT_THAT([&] { truck.Step({0.1, 0}, -0.1); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("dt must be >= 0")));
}

TEST(Saturation, ClippedCommandsRespectTheLimitsAndAreFlagged) {
  std::mt19937_64 rng(42);
  const TruckLimits limits;
  int clipped = 0, untouched = 0;
  for (int trial = 0; trial < 10000; ++trial) {
    const VelocityCommand requested{Uniform(rng, -2, 2), Uniform(rng, -4, 4)};
    const double previous = Uniform(rng, -1, 1);
    const double dt = 0.5;
    const SaturationReport r = SaturateCommand(requested, limits, previous, dt);
    EXPECT_LE(std::abs(r.command.v), limits.max_speed);
    EXPECT_LE(std::abs(r.command.v - previous), limits.max_acceleration * dt + 1e-15);
    EXPECT_LE(std::abs(r.command.omega), std::abs(r.command.v) * limits.MaxCurvature() + 1e-15);
    EXPECT_EQ(r.Any(), r.command.v != requested.v || r.command.omega != requested.omega);
    EXPECT_EQ(r.speed_clipped, std::abs(requested.v) > limits.max_speed);
    if (r.Any()) {
      ++clipped;
      EXPECT_FALSE(r.Describe().empty());
    } else {
      ++untouched;
      EXPECT_EQ(r.Describe(), "");
    }
    EXPECT_EQ(r.requested.v, requested.v);
    EXPECT_GE(r.command.omega * requested.omega, 0.0);  // ω keeps its sign
  }
  EXPECT_GT(clipped, 100);
  EXPECT_GT(untouched, 100);
}

TEST(Saturation, ReportsWhatWasClipped) {
  const TruckLimits limits;
  const SaturationReport r = SaturateCommand({1.4, 2.0}, limits);
  EXPECT_TRUE(r.speed_clipped);
  EXPECT_FALSE(r.acceleration_clipped);
  EXPECT_TRUE(r.turn_rate_clipped);
  EXPECT_EQ(r.command.v, 1.0);
  EXPECT_NEAR(r.command.omega, 1.0 / limits.MinTurningRadius(), 1e-12);
  EXPECT_EQ(r.Describe(), "speed v 1.40->1.00 m/s; turn rate w 2.00->1.75 rad/s");
  const SaturationReport none = SaturateCommand({0.5, 0.1}, limits, 0.45, 0.1);
  EXPECT_FALSE(none.Any());
  EXPECT_EQ(none.command.v, 0.5);
  const SaturationReport nan = SaturateCommand({std::nan(""), 0.1}, limits);
  EXPECT_TRUE(nan.Any());
  EXPECT_EQ(nan.command.v, 0.0);
  EXPECT_EQ(nan.command.omega, 0.0);
}

TEST(ConfigAdapters, TruckLimitsComeFromTruckParams) {
  config::TruckParams truck;
  truck.wheelbase = 0.4;
  truck.max_steering_angle = 0.4;
  truck.max_speed = 0.7;
  const TruckLimits limits = TruckLimitsFromConfig(truck);
  EXPECT_EQ(limits.max_speed, 0.7);
  EXPECT_NEAR(limits.MinTurningRadius(), truck.MinTurningRadius(), 1e-12);
}

}  // namespace
}  // namespace omniform::controllers
