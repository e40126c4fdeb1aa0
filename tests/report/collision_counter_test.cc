// CollisionCounter: footprint contact by separating axes, onsets counted
// once — and counted on what the simulator does when trucks touch.
#include "omniform/report/collision_counter.h"

#include <gtest/gtest.h>

#include "omniform/sim/sim_world.h"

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
  // 0.7 m from the disc's centre (radius 0.5, truck half-width 0.15): 5 cm clear, beyond kContactGap.
  CollisionCounter near({}, obstacles);
  near.Observe({{1, Pose{10, 0.70, 0}}});
  EXPECT_EQ(near.counts().robot_obstacle, 0);
}

// Box2D stops touching polygons a skin apart (b2_polygonRadius round each):
// trucks driven into each other and into a wall in the simulator never
// overlap, and the counter must still count both contacts.
TEST(CollisionCounter, CountsTheContactsTheSimulatorMakes) {
  config::ScenarioConfig scenario;
  scenario.name = "contact";
  scenario.colors = config::DefaultColors();
  for (int r = 1; r <= 3; ++r) {
    config::RobotConfig robot;
    robot.id = r;
    robot.color = scenario.colors[static_cast<size_t>(r - 1)].name;
    scenario.robots.push_back(robot);
  }
  scenario.robots[0].start = {0.0, 0.0, 0.0};
  scenario.robots[1].start = {1.2, 0.0, 3.14159265358979};  // facing R1
  scenario.robots[2].start = {0.0, 2.0, 0.0};               // towards the box
  config::ObstacleConfig box;
  box.type = config::ObstacleType::kBox;
  box.x = 1.3, box.y = 2.0, box.length = 0.4, box.width = 1.0;
  scenario.obstacles.push_back(box);
  sim::SimWorld world(scenario);
  CollisionCounter counter({}, scenario.obstacles);
  double closest = 1e9;
  for (int step = 0; step < 60; ++step) {  // 3 s at 0.4 m/s: 1.2 m each way
    for (int r = 1; r <= 3; ++r) world.SetCommand(r, {0.4, 0.0});
    world.Step(0.05);
    std::map<int, Pose> poses;
    for (int r = 1; r <= 3; ++r) poses[r] = world.Truck(r).pose;
    counter.Observe(poses);
    std::vector<BodyPoint> a = counter.Corners(1, poses[1]), b = counter.Corners(2, poses[2]);
    // The positive control: overlap alone (gap 0) never sees this contact.
    EXPECT_FALSE(ConvexPolygonsOverlap(a, b)) << "Box2D lets trucks overlap: the skin argument is void";
    closest = std::min(closest, poses[2].x - poses[1].x - 0.5);
  }
  EXPECT_LE(closest, kContactGap) << "the trucks were pushed together";
  EXPECT_GT(closest, 0.0);
  EXPECT_EQ(1, counter.counts().robot_robot);
  EXPECT_EQ(1, counter.counts().robot_obstacle);
}

}  // namespace
}  // namespace omniform::report
