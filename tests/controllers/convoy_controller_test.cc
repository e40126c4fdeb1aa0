// Convoy chains SB_{i−1,i}C (eqs. 10–11) and the Lyapunov functions of eqs. 8, 10, 23.
#include "omniform/controllers/convoy_controller.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "controllers/controller_test_util.h"
#include "omniform/controllers/leader_reference.h"
#include "omniform/controllers/lyapunov_functions.h"

namespace omniform::controllers {
namespace {

using testing::kPi;
using testing::Uniform;

std::vector<Pose> PerturbedConvoy(std::mt19937_64& rng, int n, double spacing, double d) {
  std::vector<Pose> poses{{0, 0, 0}};
  for (int i = 1; i < n; ++i) {
    SeparationBearingState s{spacing + Uniform(rng, -0.15, 0.15), kPi + Uniform(rng, -0.5, 0.5),
                             Uniform(rng, -0.5, 0.5)};
    poses.push_back(FollowerPoseFromSeparationBearing(poses.back(), s, d));
  }
  return poses;
}

TEST(ConvoyControl, EveryLinkRealizesItsAuxiliaryInput) {
  std::mt19937_64 rng(31);
  // l/d = 2: see TransientTurnRateGrowsByLOverDPerLink for why not 8.
  const ControllerGains gains{0.8, 1.2, 1.0, 0.25};
  const auto poses = PerturbedConvoy(rng, 10, 0.5, gains.d);
  std::vector<SeparationBearingState> links;
  ConvoyStatesFromPoses(poses, gains.d, links);
  ASSERT_EQ(links.size(), 9u);
  const VelocityCommand u1{0.3, 0.2};
  std::vector<ControlOutput> outputs;
  ConvoyControl(links, {{0.5, kPi}}, u1, gains, outputs);
  std::vector<VelocityCommand> commands{u1};
  for (const auto& o : outputs) {
    ASSERT_EQ(o.status, ControlStatus::kOk);
    commands.push_back(o.command);
  }
  const auto rate = testing::OutputRate(
      [&](const std::vector<Pose>& p) {
        std::vector<SeparationBearingState> l;
        ConvoyStatesFromPoses(p, gains.d, l);
        std::vector<double> z;
        for (const auto& s : l) z.insert(z.end(), {s.separation, s.bearing});
        return z;
      },
      poses, commands, std::vector<bool>{false, true, false, true, false, true, false, true, false, true, false, true,
                                         false, true, false, true, false, true});
  for (size_t k = 0; k < links.size(); ++k) {
    EXPECT_NEAR(rate[2 * k], gains.k1 * (0.5 - links[k].separation), 1e-6) << "link " << k;
    EXPECT_NEAR(rate[2 * k + 1], gains.k2 * WrapAngle(kPi - links[k].bearing), 1e-6) << "link " << k;
  }
}

// With every robot aligned behind the one ahead (γ = π), link k's command is
// ω_k = −(l/d)(p_ψ + ω_{k−1}): a turn of the robot ahead is answered l/d
// times faster the other way, so a transient grows by l/d per link. This is
// the law (ż = p exactly), not a numerical artefact; it is why a long convoy
// wants l/d small (convoy_controller.h).
TEST(ConvoyControl, TransientTurnRateGrowsByLOverDPerLink) {
  const ControllerGains gains{1.0, 1.0, 1.0, 0.1};
  const double spacing = 0.8;
  std::vector<SeparationBearingState> links(5, SeparationBearingState{spacing, kPi, 0.0});
  links[0].bearing = kPi - 0.01;  // only R_2 is off its bearing
  std::vector<ControlOutput> outputs;
  ConvoyControl(links, {{spacing, kPi}}, VelocityCommand{0.3, 0.0}, gains, outputs);
  for (size_t k = 1; k < outputs.size(); ++k) {
    EXPECT_NEAR(outputs[k].command.omega / outputs[k - 1].command.omega, -spacing / gains.d, 1e-9) << "link " << k;
  }
}

// A convoy of 10 robots behind a leader on the paper's sinusoid-then-line
// path (configs/paper_switching.yaml) converges: every separation and bearing
// error → 0 and every heading error stays bounded; V of eq. 10 falls. l/d = 2
// (d = 0.25 m, the truck's front bumper; 0.5 m spacing): with the default
// d = 0.1 m and 0.8 m (l/d = 8) the transient turn rates grow as 8^k down the
// chain (≈ 1e35 rad/s at R_10 from 1 % errors) and no integrator follows them.
TEST(ConvoyControl, TenRobotsConverge) {
  std::mt19937_64 rng(32);
  const ControllerGains gains{1.0, 1.0, 1.0, 0.25};
  const double spacing = 0.5;
  SegmentSpec sinusoid;
  sinusoid.kind = SegmentKind::kSinusoid;
  sinusoid.amplitude = 0.5;
  sinusoid.wavelength = 6.0;
  sinusoid.length = 12.0;
  SegmentSpec line;
  line.length = 6.0;
  const LeaderReference reference({sinusoid, line}, {0, 0, 0});
  std::vector<Pose> poses = PerturbedConvoy(rng, 10, spacing, gains.d);
  poses[0] = reference.At(0).pose;
  const std::vector<SeparationBearingTarget> desired{{spacing, kPi}};
  std::vector<SeparationBearingState> links;
  std::vector<ControlOutput> outputs;
  ConvoyStatesFromPoses(poses, gains.d, links);
  const double v_start = ConvoyLyapunov(links, desired);
  double t = 0.0, worst_heading = 0.0, worst_turn_rate = 0.0;
  const double dt = 0.002;  // transient |ω| reaches ~100 rad/s at the tail (printed below)
  auto feedback = [&](double offset, const std::vector<Pose>& at, std::vector<VelocityCommand>& commands) {
    const VelocityCommand u1 = reference.At(t + offset).velocity;
    ConvoyStatesFromPoses(at, gains.d, links);
    ConvoyControl(links, desired, u1, gains, outputs);
    commands[0] = u1;
    for (size_t k = 0; k < outputs.size(); ++k) {
      ASSERT_EQ(outputs[k].status, ControlStatus::kOk);
      commands[k + 1] = outputs[k].command;
      worst_turn_rate = std::max(worst_turn_rate, std::abs(outputs[k].command.omega));
    }
  };
  while (t < reference.Duration() - 1e-9) {
    StepTeamRk4(poses, feedback, dt);
    t += dt;
    ConvoyStatesFromPoses(poses, gains.d, links);
    for (const auto& s : links) worst_heading = std::max(worst_heading, std::abs(s.relative_heading));
  }
  ConvoyStatesFromPoses(poses, gains.d, links);
  for (size_t k = 0; k < links.size(); ++k) {
    EXPECT_NEAR(links[k].separation, spacing, 1e-6) << "link " << k;
    EXPECT_NEAR(WrapAngle(links[k].bearing - kPi), 0.0, 1e-6) << "link " << k;
    // After 20 s on the final line the headings are aligning (Remark 1: e_θ → 0 on a line).
    EXPECT_LT(std::abs(links[k].relative_heading), 0.05) << "link " << k;
  }
  // Bounded (Theorem 1): nobody turned around; the transient reaches ≈ 2 rad at the tail.
  EXPECT_LT(worst_heading, kPi);
  const double v_end = ConvoyLyapunov(links, desired);
  EXPECT_LT(v_end, 1e-3 * v_start);
  std::printf("convoy of 10: V(eq. 10) %.4g -> %.4g over %.1f s, max |e_theta| %.3f rad, max |w| %.1f rad/s\n",
              v_start, v_end, t, worst_heading, worst_turn_rate);
}

TEST(ConvoyControl, FusedFromPosesMatchesStatesThenControl) {
  std::mt19937_64 rng(33);
  const ControllerGains gains{0.9, 1.1, 1.0, 0.2};
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<Pose> poses;
    for (int i = 0; i < 12; ++i) poses.push_back(testing::RandomPose(rng));
    poses[5] = {poses[4].x - gains.d * std::cos(1.0), poses[4].y - gains.d * std::sin(1.0), 1.0};  // l = 0: singular
    std::vector<SeparationBearingState> links, fused_links;
    std::vector<ControlOutput> outputs, fused;
    ConvoyStatesFromPoses(poses, gains.d, links);
    ConvoyControl(links, {{0.6, 2.8}}, VelocityCommand{0.3, -0.2}, gains, outputs);
    ConvoyControlFromPoses(poses, {{0.6, 2.8}}, VelocityCommand{0.3, -0.2}, gains, fused_links, fused);
    ASSERT_EQ(fused.size(), outputs.size());
    EXPECT_EQ(fused[4].status, ControlStatus::kSingular);
    for (size_t k = 0; k < outputs.size(); ++k) {
      EXPECT_EQ(fused[k].status, outputs[k].status) << k;
      EXPECT_NEAR(fused_links[k].separation, links[k].separation, 1e-12) << k;
      if (outputs[k].status != ControlStatus::kOk) continue;
      EXPECT_NEAR(WrapAngle(fused_links[k].bearing - links[k].bearing), 0.0, 1e-12) << k;
      EXPECT_NEAR(fused[k].command.v, outputs[k].command.v, 1e-9 * std::max(1.0, std::abs(outputs[k].command.v))) << k;
      EXPECT_NEAR(fused[k].command.omega, outputs[k].command.omega,
                  1e-9 * std::max(1.0, std::abs(outputs[k].command.omega))) << k;
    }
  }
}

TEST(ConvoyControl, WrongNumberOfTargetsThrows) {
  std::vector<SeparationBearingState> links(3);
  std::vector<ControlOutput> outputs;
  EXPECT_THAT([&] { ConvoyControl(links, {{}, {}}, std::nullopt, {}, outputs); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("expected 1 or 3 targets")));
}

TEST(ConvoyControl, SingularLinkStopsItsRobotAndTheNextFollowsAStoppedLeader) {
  std::vector<SeparationBearingState> links{{1.0, kPi, 0.0}, {0.001, kPi, 0.0}, {1.0, kPi, 0.0}};
  std::vector<ControlOutput> outputs;
  ConvoyControl(links, {{0.8, kPi}}, VelocityCommand{0.3, 0.0}, {}, outputs);
  EXPECT_EQ(outputs[0].status, ControlStatus::kOk);
  EXPECT_EQ(outputs[1].status, ControlStatus::kSingular);
  EXPECT_EQ(outputs[2].status, ControlStatus::kOk);
  const ControlOutput alone = SeparationBearingControl(links[2], {0.8, kPi}, VelocityCommand{}, {});
  EXPECT_EQ(outputs[2].command.v, alone.command.v);
}

TEST(Lyapunov, Eq8IsZeroAtTheTargetAndWeighsTheErrors) {
  const SeparationBearingTarget desired{1.0, kPi};
  EXPECT_EQ(LeaderFollowerLyapunov({1.0, kPi, 0.0}, desired), 0.0);
  // e = (0.2, 0.1, 0.3) with P = ½ I: ½ (0.04 + 0.01 + 0.09).
  EXPECT_NEAR(LeaderFollowerLyapunov({0.8, kPi - 0.1, 0.3}, desired), 0.07, 1e-12);
  // Bearing error wraps: ψ = −π + 0.1 is 0.1 from π, not 2π − 0.1.
  EXPECT_NEAR(LeaderFollowerLyapunov({1.0, -kPi + 0.1, 0.0}, desired), 0.5 * 0.01, 1e-12);
  // P = [[1, 0.2], [0.2, 2]]: e1² + 0.4 e1 e2 + 2 e2² + ½ e3².
  EXPECT_NEAR(LeaderFollowerLyapunov({0.8, kPi - 0.1, 0.3}, desired, {1.0, 0.2, 2.0}),
              0.04 + 0.4 * 0.02 + 2 * 0.01 + 0.045, 1e-12);
  EXPECT_THAT([&] { LeaderFollowerLyapunov({}, desired, {1.0, 2.0, 1.0}); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("positive definite")));
}

TEST(Lyapunov, Eq10SumsTheLinks) {
  const std::vector<SeparationBearingState> links{{0.8, kPi - 0.1, 0.3}, {1.0, kPi, 0.2}};
  EXPECT_NEAR(ConvoyLyapunov(links, {{1.0, kPi}}), 0.07 + 0.5 * 0.04, 1e-12);
}

TEST(Lyapunov, Eq23SplitsIntoV3AndV12) {
  TriangleState t;
  t.edge12 = {1.1, 2.0, 0.1};   // e7 = −0.1, e8 = 0.5, e9 = 0.1
  t.edge13 = {1.3, -2.0, 0.2};  // e1 = −0.1, e3 = 0.2
  t.edge23 = {0.9, -1.0, 0.0};  // e4 = 0.1
  const TriangleLyapunov v = FormationLyapunov(t, {1.0, 2.5, 1.2, 1.0});
  EXPECT_NEAR(v.v3, 0.5 * (0.01 + 0.01 + 0.04), 1e-12);
  EXPECT_NEAR(v.v12, 0.5 * (0.01 + 0.25 + 0.01), 1e-12);
  EXPECT_NEAR(v.Total(), v.v3 + v.v12, 1e-15);
}

}  // namespace
}  // namespace omniform::controllers
