// Reactive behaviours: obstacle avoider, collision recovery, target pursuit,
// autonomous navigation, and the leader's reactive explorer (§VI-B.3).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "controllers/controller_test_util.h"
#include "omniform/config/leader_config.h"
#include "omniform/controllers/autonomous_navigation.h"
#include "omniform/controllers/collision_recovery.h"
#include "omniform/controllers/config_adapters.h"
#include "omniform/controllers/obstacle_avoider.h"
#include "omniform/controllers/reactive_explorer.h"
#include "omniform/controllers/target_pursuit.h"
#include "omniform/controllers/unicycle_model.h"

namespace omniform::controllers {
namespace {

using testing::kPi;

ObstacleReading At(double x, double y) { return {true, {x, y}}; }

TEST(ObstacleAvoider, LeavesTheCommandAloneWhenNothingIsNearOrBehind) {
  const ObstacleAvoiderParams params;
  const VelocityCommand nominal{0.4, 0.1};
  for (const ObstacleReading& r : {ObstacleReading{}, At(2.0, 0.0), At(-0.3, 0.1)}) {
    const VelocityCommand c = AvoidObstacle(nominal, r, params);
    EXPECT_EQ(c.v, nominal.v);
    EXPECT_EQ(c.omega, nominal.omega);
  }
}

TEST(ObstacleAvoider, TurnsAwayAndSlowsMoreWhenCloser) {
  const ObstacleAvoiderParams params;  // avoid 1.0 m, stop 0.3 m, 0.5 rad/s
  const VelocityCommand nominal{0.4, 0.0};
  const VelocityCommand far = AvoidObstacle(nominal, At(0.8, 0.3), params);   // ahead-left
  const VelocityCommand near = AvoidObstacle(nominal, At(0.4, 0.15), params);
  EXPECT_LT(far.omega, 0.0);  // obstacle on the left: turn right
  EXPECT_LT(near.omega, far.omega);
  EXPECT_LT(near.v, far.v);
  EXPECT_LT(far.v, nominal.v);
  EXPECT_GE(near.v, 0.2 * nominal.v);  // keeps rolling so that a car can turn
  EXPECT_GT(AvoidObstacle(nominal, At(0.5, -0.2), params).omega, 0.0);  // on the right: turn left
  EXPECT_GT(AvoidObstacle(nominal, At(0.5, 0.0), params).omega, 0.0);   // dead ahead: turn left
  EXPECT_LE(std::abs(AvoidObstacle(nominal, At(0.1, 0.0), params).omega), params.max_turn_rate);
}

TEST(ObstacleAvoider, BadParametersThrowNamingTheField) {
  ObstacleAvoiderParams params;
  params.stop_distance = 2.0;
  EXPECT_THAT([&] { AvoidObstacle({}, {}, params); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("ObstacleAvoiderParams.stop_distance")));
}

TEST(CollisionRecovery, BacksOffThenTurnsAwayThenIsDone) {
  const CollisionRecoveryParams params;  // back 1 s at 0.2 m/s, turn 1.5 s at 0.3 rad/s
  const RecoveryCommand back = RecoverFromCollision(0.5, 0.3, params);
  EXPECT_LT(back.command.v, 0.0);
  EXPECT_EQ(back.command.omega, 0.0);
  EXPECT_FALSE(back.done);
  // Contact on the left (β > 0): the heading swings right while reversing.
  const RecoveryCommand turn_left_contact = RecoverFromCollision(1.5, 0.3, params);
  EXPECT_LT(turn_left_contact.command.v, 0.0);
  EXPECT_LT(turn_left_contact.command.omega, 0.0);
  EXPECT_GT(RecoverFromCollision(1.5, -0.3, params).command.omega, 0.0);
  const RecoveryCommand done = RecoverFromCollision(2.6, 0.3, params);
  EXPECT_TRUE(done.done);
  EXPECT_EQ(done.command.v, 0.0);
  // Integrated: the robot ends behind where it hit, facing away from the contact side.
  Pose pose{0, 0, 0};
  for (double t = 0; t < 2.5; t += 0.01) pose = StepUnicycle(pose, RecoverFromCollision(t, 0.3, params).command, 0.01);
  EXPECT_LT(pose.x, -0.4);
  EXPECT_LT(pose.theta, -0.4);
}

TEST(CollisionRecovery, MovesAwayFromAContactBehindInsteadOfReversingIntoIt) {
  const CollisionRecoveryParams params;
  // Contact behind on the left (β = 150°): forwards, and the rear swings
  // right, away from it (a truck backing into it stays pinned there).
  const double behind_left = 150.0 * 3.14159265358979323846 / 180.0;
  EXPECT_GT(RecoverFromCollision(0.5, behind_left, params).command.v, 0.0);
  EXPECT_GT(RecoverFromCollision(1.5, behind_left, params).command.v, 0.0);
  EXPECT_GT(RecoverFromCollision(1.5, behind_left, params).command.omega, 0.0);
  EXPECT_LT(RecoverFromCollision(1.5, -behind_left, params).command.omega, 0.0);
  // Integrated: the truck's centre ends farther from the contact point than it started.
  const double contact_x = 0.3 * std::cos(behind_left), contact_y = 0.3 * std::sin(behind_left);
  Pose pose{0, 0, 0};
  for (double t = 0; t < 2.5; t += 0.01) {
    pose = StepUnicycle(pose, RecoverFromCollision(t, behind_left, params).command, 0.01);
  }
  EXPECT_GT(std::hypot(pose.x - contact_x, pose.y - contact_y), 0.3 + 0.4);
  // Ahead (|β| ≤ 90°) it still reverses.
  EXPECT_LT(RecoverFromCollision(0.5, 1.5, params).command.v, 0.0);
}

TEST(TargetPursuit, ReachesTheStandoffFromAnyDirection) {
  const TargetPursuitParams params;  // standoff 0.5 m
  for (double bearing : {0.0, 1.0, -2.0, 3.0}) {
    Pose pose{0, 0, 0};
    const double tx = 3.0 * std::cos(bearing), ty = 3.0 * std::sin(bearing);
    for (int i = 0; i < 3000; ++i) {
      const double dx = tx - pose.x, dy = ty - pose.y;
      const BodyPoint target{std::cos(pose.theta) * dx + std::sin(pose.theta) * dy,
                             -std::sin(pose.theta) * dx + std::cos(pose.theta) * dy};
      const VelocityCommand c = PursueTarget(target, params);
      EXPECT_LE(c.v, params.max_speed);
      EXPECT_LE(std::abs(c.omega), params.max_turn_rate);
      pose = StepUnicycle(pose, c, 0.01);
    }
    EXPECT_NEAR(std::hypot(tx - pose.x, ty - pose.y), params.standoff, 0.02) << "bearing " << bearing;
  }
  EXPECT_EQ(PursueTarget({std::nan(""), 0.0}, params).v, 0.0);
}

TEST(AutonomousNavigation, HeadsForTheLastSeenLeaderOrStops) {
  const AutonomousNavigationParams params;
  const VelocityCommand go = NavigateAutonomously(BodyPoint{3.0, 1.0}, {}, params);
  EXPECT_GT(go.v, 0.0);
  EXPECT_GT(go.omega, 0.0);  // goal on the left
  const VelocityCommand blocked = NavigateAutonomously(BodyPoint{3.0, 0.0}, At(0.4, 0.1), params);
  EXPECT_LT(blocked.v, go.v);
  EXPECT_LT(blocked.omega, 0.0);  // the obstacle ahead-left wins over the goal
  const VelocityCommand lost = NavigateAutonomously(std::nullopt, {}, params);
  EXPECT_EQ(lost.v, 0.0);
  EXPECT_EQ(lost.omega, 0.0);
}

// §VI-B.3: the explorer cruises straight and turns away from what it sees.
// Driven at a straight wall from every angle of approach it never comes
// nearer than 0.2 m (centre to wall; head-on is the worst, 0.24 m) and leaves
// parallel to it. With only the nearest point as input it can be trapped in a
// corner, where the nearest wall alternates (Remark 3's "maze-like" limit).
TEST(ReactiveExplorer, CruisesStraightAndTurnsAwayFromAWall) {
  config::ExplorerParams explorer;  // the config's defaults: 0.3 m/s, 1.0 m, 0.5 rad/s
  const ReactiveExplorerParams params = ExplorerParamsFromConfig(explorer);
  const VelocityCommand clear = ExploreReactively({}, params);
  EXPECT_EQ(clear.v, params.speed);
  EXPECT_EQ(clear.omega, 0.0);
  for (double degrees = 10; degrees <= 90; degrees += 10) {
    Pose pose{0, 0, degrees * kPi / 180};  // the wall is the line y = 2
    double nearest = 1e9;
    for (int i = 0; i < 3000; ++i) {
      const double distance = 2.0 - pose.y;
      nearest = std::min(nearest, distance);
      ObstacleReading reading;
      reading.valid = distance < 2.0;
      reading.nearest = {std::sin(pose.theta) * distance, std::cos(pose.theta) * distance};
      pose = StepUnicycle(pose, ExploreReactively(reading, params), 0.01);
    }
    EXPECT_GT(nearest, 0.2) << degrees << " deg";
    EXPECT_NEAR(pose.theta, 0.0, 0.05) << degrees << " deg";
  }
}

}  // namespace
}  // namespace omniform::controllers
