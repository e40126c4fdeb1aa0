// CollisionCounter: footprint overlap by separating axes, onsets counted once.
#include "omniform/report/collision_counter.h"

#include <gtest/gtest.h>

namespace omniform::report {
namespace {

using controllers::BodyPoint;
using controllers::Pose;

std::vector<BodyPoint> Square(double cx, double cy, double half) {
  return {{cx - half, cy - half}, {cx + half, cy - half}, {cx + half, cy + half}, {cx - half, cy + half}};
}

TEST(ConvexPolygonsOverlap, SeparatedTouchingAndOverlappingSquares) {
  EXPECT_TRUE(ConvexPolygonsOverlap(Square(0, 0, 1), Square(1.5, 0.5, 1)));
  EXPECT_FALSE(ConvexPolygonsOverlap(Square(0, 0, 1), Square(2.5, 0, 1)));
  EXPECT_FALSE(ConvexPolygonsOverlap(Square(0, 0, 1), Square(2.0, 0, 1)));  // sharing an edge is not a collision
  // A diamond off the square's corner (1, 1): the square's axes see overlap in
  // x and y; only the diamond's edge x + y = c separates them, for c > 2.
  const auto diamond = [](double c) {
    const double m = (c + 1) / 2;  // centre (m, m), half-diagonal 1
    return std::vector<BodyPoint>{{m - 1, m}, {m, m - 1}, {m + 1, m}, {m, m + 1}};
  };
  EXPECT_FALSE(ConvexPolygonsOverlap(Square(0, 0, 1), diamond(2.2)));
  EXPECT_TRUE(ConvexPolygonsOverlap(Square(0, 0, 1), diamond(1.8)));
}

TEST(CollisionCounter, ARobotRobotContactCountsOncePerOnset) {
  CollisionCounter counter({}, {});
  // Default footprint 0.5 × 0.3: centres closer than 0.5 m along x overlap.
  const double gaps[] = {1.0, 0.6, 0.45, 0.40, 0.45, 0.6, 0.3, 1.0};  // two onsets
  for (const double gap : gaps) counter.Observe({{1, Pose{0, 0, 0}}, {2, Pose{gap, 0, 0}}});
  EXPECT_EQ(counter.counts().robot_robot, 2);
  EXPECT_EQ(counter.counts().robot_obstacle, 0);
}

TEST(CollisionCounter, FootprintFollowsHeadingAndConfiguredSize) {
  // Side by side 0.35 m apart: clear when both face x (widths 0.3), hit when R2 turns 90°.
  CollisionCounter clear({}, {});
  clear.Observe({{1, Pose{0, 0, 0}}, {2, Pose{0, 0.35, 0}}});
  EXPECT_EQ(clear.counts().robot_robot, 0);
  CollisionCounter turned({}, {});
  turned.Observe({{1, Pose{0, 0, 0}}, {2, Pose{0, 0.35, 1.5707963}}});
  EXPECT_EQ(turned.counts().robot_robot, 1);
  CollisionCounter wide({{1, Footprint{0.5, 0.5}}, {2, Footprint{0.5, 0.5}}}, {});
  wide.Observe({{1, Pose{0, 0, 0}}, {2, Pose{0, 0.45, 0}}});
  EXPECT_EQ(wide.counts().robot_robot, 1);
}

TEST(CollisionCounter, EveryObstacleTypeIsHit) {
  std::vector<config::ObstacleConfig> obstacles(4);
  obstacles[0].type = config::ObstacleType::kBox;
  obstacles[0].x = 5;
  obstacles[0].length = 1;
  obstacles[0].width = 1;
  obstacles[1].type = config::ObstacleType::kDisc;
  obstacles[1].x = 10;
  obstacles[1].radius = 0.5;
  obstacles[2].type = config::ObstacleType::kPolygon;
  obstacles[2].vertices = {{14.5, -0.5}, {15.5, -0.5}, {15, 0.5}};
  obstacles[3].type = config::ObstacleType::kWall;
  obstacles[3].from = {20, -1};
  obstacles[3].to = {20, 1};
  CollisionCounter counter({}, obstacles);
  // Robot 1 drives along x, touching each obstacle in turn, with clear gaps between.
  for (double x = 0; x <= 22; x += 0.1) counter.Observe({{1, Pose{x, 0, 0}}});
  EXPECT_EQ(counter.counts().robot_obstacle, 4);
  // 0.7 m from the disc's centre (radius 0.5, truck half-width 0.15): clear.
  CollisionCounter near({}, obstacles);
  near.Observe({{1, Pose{10, 0.66, 0}}});
  EXPECT_EQ(near.counts().robot_obstacle, 0);
}

}  // namespace
}  // namespace omniform::report
