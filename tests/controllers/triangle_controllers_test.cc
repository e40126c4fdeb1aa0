// The three-robot laws: dilation SB_12 B_123 (eqs. 15–17) and formation
// shape S_13 S_23 C (eqs. 20–22), their singularity (collinear robots) and
// the stability monitor V3 of eq. 23 along an SSC run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "controllers/controller_test_util.h"
#include "omniform/controllers/dilation_controller.h"
#include "omniform/controllers/lyapunov_functions.h"
#include "omniform/controllers/relative_state.h"
#include "omniform/controllers/separation_separation_controller.h"

namespace omniform::controllers {
namespace {

using testing::kPi;
using testing::RandomPose;
using testing::Uniform;

std::vector<double> DilationOutput(const std::vector<Pose>& p, double d) {
  const TriangleState t = TriangleStateFromPoses(p[0], p[1], p[2], d);
  return {t.edge12.separation, t.edge12.bearing, t.edge13.bearing, t.edge23.bearing};
}

std::vector<double> ShapeOutput(const std::vector<Pose>& p, double d) {
  const TriangleState t = TriangleStateFromPoses(p[0], p[1], p[2], d);
  return {t.edge12.separation, t.edge12.bearing, t.edge13.separation, t.edge23.separation};
}

// The isosceles triangle of configs/paper_switching.yaml, 1 m behind R_1.
std::vector<Pose> DesiredTriangle() { return {{0, 0, 0}, {-1.0, 0.7, 0}, {-1.0, -0.7, 0}}; }

TEST(DilationControl, OutputRateEqualsAuxiliaryInputAtRandomStates) {
  std::mt19937_64 rng(21);
  const ControllerGains gains{0.9, 1.2, 1.0, 0.1};
  int tested = 0;
  double worst = 0;
  for (int trial = 0; trial < 20000 && tested < 1000; ++trial) {
    const std::vector<Pose> poses{RandomPose(rng), RandomPose(rng), RandomPose(rng)};
    const TriangleState t = TriangleStateFromPoses(poses[0], poses[1], poses[2], gains.d);
    if (std::min({t.edge12.separation, t.edge13.separation, t.edge23.separation}) < 0.3) continue;
    const DilationTarget desired{Uniform(rng, 0.5, 2), Uniform(rng, -kPi, kPi), Uniform(rng, -kPi, kPi),
                                 Uniform(rng, -kPi, kPi)};
    const VelocityCommand u1{Uniform(rng, -0.5, 0.8), Uniform(rng, -1, 1)};
    const TriangleControlOutput out = DilationControl(t, desired, u1, gains);
    ASSERT_EQ(out.r2.status, ControlStatus::kOk);
    if (out.r3.status != ControlStatus::kOk || out.r3.condition_number > 10) continue;
    ++tested;
    const auto rate = testing::OutputRate([&](const auto& p) { return DilationOutput(p, gains.d); }, poses,
                                          {u1, out.r2.command, out.r3.command}, {false, true, true, true});
    const double p[4] = {gains.k1 * (desired.scale - t.edge12.separation),
                         gains.k2 * WrapAngle(desired.bearing12 - t.edge12.bearing),
                         gains.k2 * WrapAngle(desired.bearing13 - t.edge13.bearing),
                         gains.k2 * WrapAngle(desired.bearing23 - t.edge23.bearing)};
    for (int k = 0; k < 4; ++k) worst = std::max(worst, std::abs(rate[k] - p[k]));
  }
  EXPECT_GE(tested, 500);
  EXPECT_LT(worst, 1e-6);
}

TEST(SeparationSeparationControl, OutputRateEqualsAuxiliaryInputAtRandomStates) {
  std::mt19937_64 rng(22);
  const ControllerGains gains{0.9, 1.2, 1.0, 0.1};
  int tested = 0;
  double worst = 0;
  for (int trial = 0; trial < 20000 && tested < 1000; ++trial) {
    const std::vector<Pose> poses{RandomPose(rng), RandomPose(rng), RandomPose(rng)};
    const TriangleState t = TriangleStateFromPoses(poses[0], poses[1], poses[2], gains.d);
    if (std::min({t.edge12.separation, t.edge13.separation, t.edge23.separation}) < 0.3) continue;
    const SeparationSeparationTarget desired{Uniform(rng, 0.5, 2), Uniform(rng, -kPi, kPi), Uniform(rng, 0.5, 2),
                                             Uniform(rng, 0.5, 2)};
    const VelocityCommand u1{Uniform(rng, -0.5, 0.8), Uniform(rng, -1, 1)};
    const TriangleControlOutput out = SeparationSeparationControl(t, desired, u1, gains);
    ASSERT_EQ(out.r2.status, ControlStatus::kOk);
    if (out.r3.status != ControlStatus::kOk || out.r3.condition_number > 10) continue;
    ++tested;
    const auto rate = testing::OutputRate([&](const auto& p) { return ShapeOutput(p, gains.d); }, poses,
                                          {u1, out.r2.command, out.r3.command}, {false, true, false, false});
    const double p[4] = {gains.k1 * (desired.separation12 - t.edge12.separation),
                         gains.k2 * WrapAngle(desired.bearing12 - t.edge12.bearing),
                         gains.k1 * (desired.separation13 - t.edge13.separation),
                         gains.k1 * (desired.separation23 - t.edge23.separation)};
    for (int k = 0; k < 4; ++k) worst = std::max(worst, std::abs(rate[k] - p[k]));
    // A moving target (a change of formation): R_3's rows add the desired
    // separations' rates, l̇13 = p + l̇13^d and l̇23 = p + l̇23^d.
    const SeparationRates rates{Uniform(rng, -0.3, 0.3), Uniform(rng, -0.3, 0.3)};
    const ControlOutput moving = SeparationSeparationFollowerControl(
        t.edge13, t.edge23, desired.separation13, desired.separation23, u1, out.r2.command, gains, {}, rates);
    const auto moving_rate = testing::OutputRate([&](const auto& at) { return ShapeOutput(at, gains.d); }, poses,
                                                 {u1, out.r2.command, moving.command}, {false, true, false, false});
    worst = std::max({worst, std::abs(moving_rate[2] - (p[2] + rates.rate13)),
                      std::abs(moving_rate[3] - (p[3] + rates.rate23))});
  }
  EXPECT_GE(tested, 500);
  EXPECT_LT(worst, 1e-6);
}

// Closed loop of a three-robot law: R_1 at constant (v, ω), R_2 and R_3 from a perturbed triangle. Returns the four
// output errors sampled every 10 ms and the V3 values of eq. 23.
template <typename Law, typename Output, typename Errors>
void RunTriangle(const VelocityCommand& u1, Law law, Output output, Errors errors, std::vector<double>& times,
                 std::vector<std::vector<double>>& e, std::vector<double>* v3 = nullptr,
                 const SeparationSeparationTarget* shape = nullptr) {
  const double d = 0.1, dt = 0.01;
  std::vector<Pose> poses = DesiredTriangle();
  poses[1].x += 0.25, poses[1].y -= 0.15, poses[1].theta += 0.3;
  poses[2].x -= 0.2, poses[2].y -= 0.2, poses[2].theta -= 0.25;
  e.assign(4, {});
  auto feedback = [&](double, const std::vector<Pose>& at, std::vector<VelocityCommand>& commands) {
    const TriangleControlOutput out = law(TriangleStateFromPoses(at[0], at[1], at[2], d), u1);
    ASSERT_EQ(out.r2.status, ControlStatus::kOk);
    ASSERT_EQ(out.r3.status, ControlStatus::kOk);
    commands = {u1, out.r2.command, out.r3.command};
  };
  for (int step = 0; step <= 1000; ++step) {
    const std::vector<double> err = errors(output(poses, d));
    times.push_back(step * dt);
    for (int k = 0; k < 4; ++k) e[k].push_back(err[k]);
    if (v3) v3->push_back(FormationLyapunov(TriangleStateFromPoses(poses[0], poses[1], poses[2], d), *shape).v3);
    StepTeamRk4(poses, feedback, dt);
  }
}

TEST(DilationControl, ClosedLoopErrorsDecayAtTheGains) {
  const ControllerGains gains{0.7, 1.4, 1.0, 0.1};
  const auto target_poses = DesiredTriangle();
  const auto z_d = DilationOutput(target_poses, gains.d);
  const DilationTarget desired{z_d[0], z_d[1], z_d[2], z_d[3]};
  std::vector<double> times;
  std::vector<std::vector<double>> e;
  RunTriangle({0.3, 0.05}, [&](const TriangleState& t, const VelocityCommand& u1) { return DilationControl(t, desired, u1, gains); },
              DilationOutput,
              [&](const std::vector<double>& z) {
                return std::vector<double>{z_d[0] - z[0], WrapAngle(z_d[1] - z[1]), WrapAngle(z_d[2] - z[2]),
                                           WrapAngle(z_d[3] - z[3])};
              },
              times, e);
  const double gain[4] = {gains.k1, gains.k2, gains.k2, gains.k2};
  for (int k = 0; k < 4; ++k) {
    const double rate = testing::FittedDecayRate(times, e[k]);
    EXPECT_NEAR(rate, gain[k], 0.05 * gain[k]) << "output " << k;
    std::printf("dilation output %d fitted rate %.6f (gain %.2f)\n", k, rate, gain[k]);
  }
}

TEST(SeparationSeparationControl, ClosedLoopErrorsDecayAtTheGainsAndV3Falls) {
  const ControllerGains gains{0.7, 1.4, 1.0, 0.1};
  const auto z_d = ShapeOutput(DesiredTriangle(), gains.d);
  const SeparationSeparationTarget desired{z_d[0], z_d[1], z_d[2], z_d[3]};
  std::vector<double> times, v3;
  std::vector<std::vector<double>> e;
  RunTriangle(
      {0.3, 0.0}, [&](const TriangleState& t, const VelocityCommand& u1) { return SeparationSeparationControl(t, desired, u1, gains); },
      ShapeOutput,
      [&](const std::vector<double>& z) {
        return std::vector<double>{z_d[0] - z[0], WrapAngle(z_d[1] - z[1]), z_d[2] - z[2], z_d[3] - z[3]};
      },
      times, e, &v3, &desired);
  const double gain[4] = {gains.k1, gains.k2, gains.k1, gains.k1};
  for (int k = 0; k < 4; ++k) {
    const double rate = testing::FittedDecayRate(times, e[k]);
    EXPECT_NEAR(rate, gain[k], 0.05 * gain[k]) << "output " << k;
    std::printf("SSC output %d fitted rate %.6f (gain %.2f)\n", k, rate, gain[k]);
  }
  // Eq. 23's V3 (separations to both leaders, heading error to R_1) with R_1
  // on a line (Theorem 3's assumptions): it falls by orders of magnitude over
  // the 10 s. (On a turn e3 settles at a non-zero value, so V3 does not go to 0.)
  EXPECT_LT(v3.back(), 1e-3 * v3.front());
  std::printf("SSC: V3 %.4g -> %.4g\n", v3.front(), v3.back());
}

TEST(TriangleControllers, DecentralizedFollowerMatchesCentralizedWithTheSameMiddleVelocity) {
  std::mt19937_64 rng(23);
  const ControllerGains gains;
  for (int trial = 0; trial < 200; ++trial) {
    const TriangleState t = TriangleStateFromPoses(RandomPose(rng), RandomPose(rng), RandomPose(rng), gains.d);
    const VelocityCommand u1{0.3, 0.1};
    const TriangleControlOutput dil = DilationControl(t, {1.0, 2.5, -2.5, -1.6}, u1, gains);
    const ControlOutput r3 = DilationFollowerControl(t.edge13, t.edge23, -2.5, -1.6, u1, dil.r2.command, gains);
    EXPECT_EQ(r3.status, dil.r3.status);
    EXPECT_EQ(r3.command.v, dil.r3.command.v);
    const TriangleControlOutput ssc = SeparationSeparationControl(t, {1.0, 2.5, 1.2, 1.4}, u1, gains);
    const ControlOutput s3 =
        SeparationSeparationFollowerControl(t.edge13, t.edge23, 1.2, 1.4, u1, ssc.r2.command, gains);
    EXPECT_EQ(s3.status, ssc.r3.status);
    EXPECT_EQ(s3.command.omega, ssc.r3.command.omega);
  }
}

// §IV-A: "If R_i were collinear, SSC would not be defined" — nor is the
// dilation law's R_3 block. R_3's reference point on the line O_1 O_2.
TEST(TriangleControllers, CollinearRobotsAreSingular) {
  const double d = 0.1;
  const Pose r1{0, 0, 0}, r2{-1.0, 0, 0};
  const Pose r3_collinear{-2.0 - d, 0, 0};  // P_3 = (−2, 0)
  const Pose r3_fine{-2.0 - d, 0.5, 0};
  const ControllerGains gains;
  const TriangleState bad = TriangleStateFromPoses(r1, r2, r3_collinear, d);
  const TriangleState good = TriangleStateFromPoses(r1, r2, r3_fine, d);
  const TriangleControlOutput ssc = SeparationSeparationControl(bad, {1.1, kPi, 2.0, 1.0}, std::nullopt, gains);
  EXPECT_EQ(ssc.r2.status, ControlStatus::kOk);  // R_2's block is unaffected
  EXPECT_EQ(ssc.r3.status, ControlStatus::kSingular);
  EXPECT_EQ(ssc.r3.command.v, 0.0);
  EXPECT_EQ(ssc.r3.command.omega, 0.0);
  EXPECT_EQ(DilationControl(bad, {1.1, kPi, kPi, kPi}, std::nullopt, gains).r3.status, ControlStatus::kSingular);
  EXPECT_EQ(SeparationSeparationControl(good, {1.1, kPi, 2.0, 1.0}, std::nullopt, gains).r3.status,
            ControlStatus::kOk);
  EXPECT_EQ(DilationControl(good, {1.1, kPi, kPi, kPi}, std::nullopt, gains).r3.status, ControlStatus::kOk);
  // A stricter threshold refuses the nearly collinear one too.
  SingularityParams strict;
  strict.max_condition_number = 3.0;
  EXPECT_EQ(SeparationSeparationControl(good, {1.1, kPi, 2.0, 1.0}, std::nullopt, gains, strict).r3.status,
            ControlStatus::kSingular);
}

}  // namespace
}  // namespace omniform::controllers
