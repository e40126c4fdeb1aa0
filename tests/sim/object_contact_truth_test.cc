// Which trucks touch a movable object (§VI-B.4): SimWorld's ObjectState
// contact_robots, published by the simulator as SIM.OBJECT_TRUTH's
// contact_robots. Three trucks round a box, driven in and out one by one.
#include "omniform/sim/sim_world.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

namespace omniform::sim {
namespace {

using ::testing::ElementsAre;
using ::testing::IsEmpty;

config::RobotConfig Robot(int id, double x, double y, double theta) {
  config::RobotConfig robot;
  robot.id = id;
  robot.start = {x, y, theta};
  return robot;
}

constexpr double kPi = 3.14159265358979323846;

// A 0.4 m × 0.6 m box of 0.5 kg at the origin, μ = 0.3 (1.5 N of floor
// friction: one truck's 3 N moves it); R1 ahead of it facing away, R2 and
// R3 behind it facing it, each 5 cm clear of it.
config::ScenarioConfig World() {
  config::ScenarioConfig scenario;
  scenario.robots = {Robot(1, 0.50, 0.0, 0.0), Robot(2, -0.50, 0.2, 0.0), Robot(3, -0.50, -0.2, 0.0)};
  config::ObjectConfig box;
  box.length = 0.4;
  box.width = 0.6;
  box.mass = 0.5;
  box.friction = 0.3;
  box.carried = true;
  scenario.objects = {box};
  return scenario;
}

TEST(ObjectContactTruth, NamesExactlyTheTrucksThatTouchTheObject) {
  SimWorld world(World());
  world.Step(0.5);
  EXPECT_THAT(world.Object(0).contact_robots, IsEmpty());
  EXPECT_FALSE(world.Object(0).in_contact);

  // R3 drives into the box and holds it against nothing: only R3 touches.
  world.SetCommand(3, {0.1, 0.0});
  world.Step(1.0);
  EXPECT_THAT(world.Object(0).contact_robots, ElementsAre(3));
  EXPECT_TRUE(world.Object(0).in_contact);

  // R2 joins; the two push the box on into R1, which is stopped: all three.
  world.SetCommand(2, {0.1, 0.0});
  world.Step(2.0);
  EXPECT_THAT(world.Object(0).contact_robots, ElementsAre(1, 2, 3));
  EXPECT_TRUE(world.Truck(1).in_contact);

  // R1 drives away faster than the others push: R2 and R3 only.
  world.SetCommand(1, {0.5, 0.0});
  world.Step(1.0);
  EXPECT_THAT(world.Object(0).contact_robots, ElementsAre(2, 3));

  // Everybody backs off the box (R1 is gone already): nobody.
  world.SetCommand(2, {-0.2, 0.0});
  world.SetCommand(3, {-0.2, 0.0});
  world.Step(1.0);
  EXPECT_THAT(world.Object(0).contact_robots, IsEmpty());
  EXPECT_FALSE(world.Object(0).in_contact);
}

TEST(ObjectContactTruth, TrucksTouchingEachOtherAreNotObjectContacts) {
  // R2 drives into R1's side, far from the box: truck contact, no object contact.
  config::ScenarioConfig scenario = World();
  scenario.robots = {Robot(1, 3.0, 0.0, 0.0), Robot(2, 3.0, -0.8, kPi / 2), Robot(3, -1.0, 0.0, 0.0)};
  SimWorld world(scenario);
  world.SetCommand(2, {0.2, 0.0});
  world.Step(3.0);
  EXPECT_TRUE(world.Truck(2).in_contact);
  EXPECT_GE(world.contacts().robot_robot, 1u);
  EXPECT_THAT(world.Object(0).contact_robots, IsEmpty());
}

}  // namespace
}  // namespace omniform::sim
