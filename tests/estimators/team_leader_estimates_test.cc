// The followers' leader estimates from TEAM.POSE (§V-B, estimators.
// controller_input: team_localizer): the relative state against hand-derived
// cases, the angle wrap, the fallback for an unsolved pose, and the agent's
// wiring over memq://.
#include "omniform/estimators/team_leader_estimates.h"

#include <gtest/gtest.h>

#include <cmath>

#include "agent_test_util.h"

namespace omniform::estimators {
namespace {

constexpr double kPi = 3.14159265358979323846;
using E = omniform_msgs::leader_estimate_t;

omniform_msgs::robot_pose_t RobotPose(int robot, double x, double y, double theta, bool valid = true) {
  omniform_msgs::robot_pose_t p{};
  p.robot = robot;
  p.valid = valid;
  p.x = x;
  p.y = y;
  p.theta = theta;
  p.sigma_xy = 0.01;
  return p;
}

omniform_msgs::team_pose_t TeamPose(int64_t tick, std::vector<omniform_msgs::robot_pose_t> poses) {
  omniform_msgs::team_pose_t t{};
  t.utime = tick * 50000;
  t.tick = tick;
  t.mode = omniform_msgs::team_pose_t::MODE_TRIANGULATION;
  t.scale = 1.0;
  t.num_robots = static_cast<int16_t>(poses.size());
  t.poses = std::move(poses);
  t.visible.assign(t.poses.size(), std::vector<int8_t>(t.poses.size(), 1));
  return t;
}

TEST(TeamLeaderEstimates, RelativeStateOfAHandDerivedPair) {
  // Follower R2 at the origin facing +y; leader R1 at (1, 1) facing −3π/4:
  // ρ = √2; the leader lies at 45° in R1's frame, i.e. 45° to the right of
  // R2's heading, β = π/4 − π/2 = −π/4; θ1 − θ2 = −3π/4 − π/2 = −5π/4 ≡ 3π/4.
  const auto pose = TeamPose(1, {RobotPose(1, 1.0, 1.0, -3 * kPi / 4), RobotPose(2, 0.0, 0.0, kPi / 2)});
  const std::optional<TeamRelativeState> s = RelativeStateFromTeamPose(pose, 2, 1);
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->range, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(s->bearing, -kPi / 4, 1e-12);
  EXPECT_NEAR(s->relative_heading, 3 * kPi / 4, 1e-12);
  // The reverse view: R1 sees R2 at 225° of R1's frame less its heading −135°: straight ahead.
  const std::optional<TeamRelativeState> r = RelativeStateFromTeamPose(pose, 1, 2);
  ASSERT_TRUE(r);
  EXPECT_NEAR(r->bearing, 0.0, 1e-12);
  EXPECT_NEAR(r->relative_heading, -3 * kPi / 4, 1e-12);
}

TEST(TeamLeaderEstimates, BearingAndHeadingWrapIntoMinusPiPi) {
  // Leader just above the −x axis (atan2 ≈ π) seen by a follower facing
  // −3π/4: β = π − ε + 3π/4 = 7π/4 − ε ≡ −π/4 − ε; headings 3π/4 − (−3π/4) ≡ −π/2.
  const double epsilon = 1e-3;
  const auto pose = TeamPose(
      1, {RobotPose(1, -1.0, std::tan(epsilon), 3 * kPi / 4), RobotPose(3, 0.0, 0.0, -3 * kPi / 4)});
  const std::optional<TeamRelativeState> s = RelativeStateFromTeamPose(pose, 3, 1);
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->bearing, -kPi / 4 - epsilon, 1e-9);
  EXPECT_NEAR(s->relative_heading, -kPi / 2, 1e-12);
  EXPECT_GT(s->bearing, -kPi);
  EXPECT_LE(s->bearing, kPi);
}

TEST(TeamLeaderEstimates, NoRelativeStateWithoutTwoSolvedPoses) {
  const auto valid1 = RobotPose(1, 0.0, 0.0, 0.0);
  EXPECT_FALSE(RelativeStateFromTeamPose(TeamPose(1, {valid1, RobotPose(2, -1, 0, 0, false)}), 2, 1));
  EXPECT_FALSE(RelativeStateFromTeamPose(TeamPose(1, {RobotPose(1, 0, 0, 0, false), RobotPose(2, -1, 0, 0)}), 2, 1));
  EXPECT_FALSE(RelativeStateFromTeamPose(TeamPose(1, {valid1}), 2, 1));  // R2 not in the message
  EXPECT_FALSE(RelativeStateFromTeamPose(TeamPose(1, {valid1, RobotPose(2, NAN, 0, 0)}), 2, 1));
  EXPECT_FALSE(RelativeStateFromTeamPose(TeamPose(1, {valid1, RobotPose(2, 0, 0, 1.0)}), 2, 1));  // ρ = 0
}

TEST(TeamLeaderEstimates, PublishesEveryPairEachTickLostWhenAPoseIsUnsolved) {
  agents::Bus bus("memq://");
  agents::WallClock clock;
  TeamLeaderEstimates agent(bus, clock, {{2, {1}}, {3, {1, 2}}});
  testing::Collector<E> two(bus, "R2.LEADER_ESTIMATE");
  testing::Collector<E> three(bus, "R3.LEADER_ESTIMATE");
  bus.Start();
  agent.Start();
  // Tick 1: R3 unsolved from the start; tick 2: all solved; tick 3: R2 unsolved.
  bus.Publish(messages::kTeamPoseChannel, TeamPose(1, {RobotPose(1, 0, 0, 0), RobotPose(2, -0.866, 0.5, 0),
                                                       RobotPose(3, 0, 0, 0, false)}));
  bus.Publish(messages::kTeamPoseChannel, TeamPose(2, {RobotPose(1, 0, 0, 0), RobotPose(2, -0.866, 0.5, 0),
                                                       RobotPose(3, -0.866, -0.5, 0.1)}));
  bus.Publish(messages::kTeamPoseChannel, TeamPose(2, {RobotPose(1, 5, 5, 0), RobotPose(2, 0, 0, 0),
                                                       RobotPose(3, 1, 1, 0)}));  // a repeat of tick 2: ignored
  bus.Publish(messages::kTeamPoseChannel, TeamPose(3, {RobotPose(1, 0, 0, 0), RobotPose(2, 0, 0, 0, false),
                                                       RobotPose(3, -0.866, -0.5, 0.1)}));
  ASSERT_TRUE(two.WaitForCount(3));
  ASSERT_TRUE(three.WaitForCount(6));
  agent.Stop();
  const std::vector<E> to2 = two.Messages(), to3 = three.Messages();
  ASSERT_EQ(3u, to2.size());
  ASSERT_EQ(6u, to3.size());
  for (int64_t k = 0; k < 2; ++k) {
    EXPECT_EQ(k + 1, to2[static_cast<size_t>(k)].tick);
    EXPECT_EQ(2, to2[static_cast<size_t>(k)].robot);
    EXPECT_EQ(1, to2[static_cast<size_t>(k)].leader);
    EXPECT_EQ(+E::STATUS_TRACKING, +to2[static_cast<size_t>(k)].status);
    EXPECT_NEAR(1.0, to2[static_cast<size_t>(k)].rho, 1e-3);
    EXPECT_NEAR(-kPi / 6, to2[static_cast<size_t>(k)].beta, 1e-3);  // R1 30° right of R2's heading
    // No velocity from the localizer: pure feedback.
    EXPECT_TRUE(std::isnan(to2[static_cast<size_t>(k)].leader_v));
    EXPECT_TRUE(std::isnan(to2[static_cast<size_t>(k)].leader_omega));
    EXPECT_EQ(0, to2[static_cast<size_t>(k)].state_size);
  }
  // Tick 3: R2's own pose unsolved, so is its view of R1.
  EXPECT_EQ(3, to2[2].tick);
  EXPECT_EQ(+E::STATUS_LOST, +to2[2].status);
  EXPECT_TRUE(std::isnan(to2[2].rho));
  // R3's estimates, by tick and leader (1 before 2).
  EXPECT_EQ(+E::STATUS_UNINITIALIZED, +to3[0].status);  // tick 1, leader 1: R3 never solved yet
  EXPECT_EQ(+E::STATUS_UNINITIALIZED, +to3[1].status);
  EXPECT_TRUE(std::isnan(to3[0].rho));
  EXPECT_EQ(+E::STATUS_TRACKING, +to3[2].status);  // tick 2
  EXPECT_NEAR(1.0, to3[2].rho, 1e-3);
  EXPECT_NEAR(kPi / 6 - 0.1, to3[2].beta, 1e-3);
  EXPECT_NEAR(-0.1, to3[2].relative_heading, 1e-12);
  EXPECT_EQ(+E::STATUS_TRACKING, +to3[3].status);
  EXPECT_NEAR(1.0, to3[3].rho, 1e-3);
  EXPECT_EQ(3, to3[4].tick);
  EXPECT_EQ(+E::STATUS_TRACKING, +to3[4].status);  // leader 1 still solved
  EXPECT_EQ(2, to3[5].leader);
  EXPECT_EQ(+E::STATUS_LOST, +to3[5].status);  // R2 unsolved: lost for the mode logic
  EXPECT_TRUE(std::isnan(to3[5].rho));
  EXPECT_NEAR(0.05, to3[5].seconds_since_measurement, 1e-9);
  EXPECT_EQ(4u, agent.unsolved());  // R3's two of tick 1, R2's and R3's of R2 of tick 3
}

}  // namespace
}  // namespace omniform::estimators
