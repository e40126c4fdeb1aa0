// The Box2D world's trucks against the kinematic truck model and the
// physical properties of docs/DESIGN.md "Simulator".
#include "omniform/sim/sim_world.h"

#include <gtest/gtest.h>

#include <cmath>

#include "omniform/controllers/car_like_model.h"
#include "omniform/controllers/config_adapters.h"

namespace omniform::sim {
namespace {

config::RobotConfig Robot(int id, double x, double y, double theta = 0.0) {
  config::RobotConfig robot;
  robot.id = id;
  robot.start = {x, y, theta};
  return robot;
}

config::ScenarioConfig Scenario(std::vector<config::RobotConfig> robots, double physics_step = 0.002) {
  config::ScenarioConfig scenario;
  scenario.run.physics_step = physics_step;
  scenario.robots = std::move(robots);
  return scenario;
}

// The default step and the coarser ones a large swarm may take (sim_world.h):
// every physical property below must hold at each.
constexpr double kPhysicsSteps[] = {0.002, 0.005, 0.010};

TEST(SimWorld, StraightLineSpeedFollowsTheConfiguredLag) {
  for (const double step : kPhysicsSteps) {
    SCOPED_TRACE(step);
    const config::ScenarioConfig scenario = Scenario({Robot(1, 0, 0)}, step);
    SimWorld world(scenario);
    controllers::CarLikeTruck model(controllers::TruckLimitsFromConfig(scenario.robots[0].truck), {});
    const controllers::VelocityCommand command{0.6, 0.0};
    world.SetCommand(1, command);
    double worst = 0.0;
    for (int k = 0; k < 200; ++k) {  // 2 s in 10 ms slices
      world.Step(0.01);
      model.Step(command, 0.01);
      worst = std::max(worst, std::abs(world.Truck(1).speed - model.speed()));
    }
    // Box2D integrates the same first-order response with its own (float,
    // semi-implicit) stepping: within 1 % of the commanded speed.
    EXPECT_LT(worst, 0.006);
    EXPECT_NEAR(0.6, world.Truck(1).speed, 1e-3);
    EXPECT_NEAR(0.0, world.Truck(1).pose.y, 1e-4);
  }
}

TEST(SimWorld, TightestCircleHasTheTurningRadiusAndNoSlip) {
  for (const double step : kPhysicsSteps) {
    SCOPED_TRACE(step);
    const config::ScenarioConfig scenario = Scenario({Robot(1, 0, 0)}, step);
    SimWorld world(scenario);
    const double radius = scenario.robots[0].truck.MinTurningRadius();
    world.SetCommand(1, {0.5, 5.0});  // asks for far more turn than the steering allows
    world.Step(3.0);                  // settle
    double worst_slip = 0.0;
    double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
    for (int k = 0; k < 1000; ++k) {  // 10 s: more than one full circle
      world.Step(0.01);
      const TruckState s = world.Truck(1);
      worst_slip = std::max(worst_slip, std::abs(s.lateral_speed));
      min_x = std::min(min_x, s.pose.x);
      max_x = std::max(max_x, s.pose.x);
      min_y = std::min(min_y, s.pose.y);
      max_y = std::max(max_y, s.pose.y);
    }
    const double measured = 0.25 * ((max_x - min_x) + (max_y - min_y));
    EXPECT_NEAR(radius, measured, 0.05 * radius) << "min turning radius " << radius;
    EXPECT_LT(worst_slip, 0.01);
  }
}

TEST(SimWorld, TruckDrivenIntoAWallAtTopSpeedStopsAtIt) {
  for (const double step : kPhysicsSteps) {
    SCOPED_TRACE(step);
    config::ScenarioConfig scenario = Scenario({Robot(1, 0, 0)}, step);
    config::ObstacleConfig wall;
    wall.type = config::ObstacleType::kWall;
    wall.from = {2.0, -1.0};
    wall.to = {2.0, 1.0};
    wall.thickness = 0.02;  // thin: tunnelling would show
    scenario.obstacles.push_back(wall);
    SimWorld world(scenario);
    world.SetCommand(1, {scenario.robots[0].truck.max_speed, 0.0});
    bool touched = false;
    for (int k = 0; k < 600; ++k) {
      world.Step(0.01);
      const TruckState s = world.Truck(1);
      // The chassis front never passes the wall's near face (with Box2D's slop).
      ASSERT_LT(s.pose.x + scenario.robots[0].truck.length / 2, 2.0 - 0.01 + 0.012) << k;
      touched = touched || s.in_contact;
    }
    EXPECT_TRUE(touched);
    EXPECT_GE(world.contacts().robot_obstacle, 1u);
    EXPECT_NEAR(0.0, world.Truck(1).speed, 0.02);
  }
}

config::ObjectConfig Box() {
  config::ObjectConfig box;
  box.x = 1.0;
  box.length = 0.6;
  box.width = 0.9;
  box.mass = 1.0;
  box.friction = 0.5;  // μ m g = 4.9 N > one truck's m a_max = 3 N
  return box;
}

TEST(SimWorld, ThreeTrucksMoveTheBoxOneCannot) {
  for (const double step : kPhysicsSteps) {
    SCOPED_TRACE(step);
    {
      config::ScenarioConfig scenario = Scenario({Robot(1, 0.4, 0)}, step);
      scenario.objects.push_back(Box());
      SimWorld world(scenario);
      world.SetCommand(1, {0.3, 0.0});
      world.Step(2.0);  // the impact itself shoves the box a little (momentum)
      const double after_impact = world.Object(0).pose.x;
      world.Step(3.0);  // then 3 N of push against 4.9 N of floor friction: stuck
      EXPECT_NEAR(after_impact, world.Object(0).pose.x, 1e-3);
      EXPECT_TRUE(world.Object(0).in_contact);
      EXPECT_GE(world.contacts().robot_object, 1u);
    }
    config::ScenarioConfig scenario = Scenario({Robot(1, 0.4, 0.3), Robot(2, 0.4, 0.0), Robot(3, 0.4, -0.3)}, step);
    scenario.objects.push_back(Box());
    SimWorld world(scenario);
    for (int r = 1; r <= 3; ++r) world.SetCommand(r, {0.3, 0.0});
    world.Step(2.0);
    const double after_impact = world.Object(0).pose.x;
    world.Step(3.0);  // 9 N against 4.9 N: the box goes along at the trucks' speed
    EXPECT_GT(world.Object(0).pose.x - after_impact, 0.5);
    EXPECT_TRUE(world.Object(0).in_contact);
  }
}

TEST(SimWorld, RestrainedTruckDoesNotMoveEvenWhenPushed) {
  const config::ScenarioConfig scenario = Scenario({Robot(1, 0, 0), Robot(2, 1.0, 0)});
  SimWorld world(scenario);
  world.SetRestrained(2, true);
  world.SetCommand(1, {0.5, 0.0});
  world.SetCommand(2, {0.5, 0.3});
  world.Step(4.0);
  EXPECT_EQ(1.0, world.Truck(2).pose.x);
  EXPECT_EQ(0.0, world.Truck(2).pose.y);
  EXPECT_TRUE(world.Truck(2).restrained);
  EXPECT_GE(world.contacts().robot_robot, 1u);
  world.SetRestrained(2, false);
  world.SetCommand(1, {0.0, 0.0});
  world.Step(2.0);
  EXPECT_GT(world.Truck(2).pose.x, 1.2);  // released, it drives off
}

// Whether Box2D keeps robot 1's body awake (the only dynamic body here).
bool TruckAwake(const SimWorld& world) {
  for (const b2Body* body = world.world().GetBodyList(); body != nullptr; body = body->GetNext()) {
    if (body->GetType() == b2_dynamicBody) return body->IsAwake();
  }
  return false;
}

TEST(SimWorld, StoppedTruckSleepsAndWakesOnTheNextCommand) {
  SimWorld world(Scenario({Robot(1, 0, 0)}));
  world.SetCommand(1, {0.5, 0.2});
  world.Step(2.0);
  EXPECT_TRUE(TruckAwake(world));
  world.SetCommand(1, {0.0, 0.0});
  world.Step(3.0);  // stops within about 1 s, then Box2D's 0.5 s at rest
  const controllers::Pose parked = world.Truck(1).pose;
  EXPECT_FALSE(TruckAwake(world));
  world.Step(1.0);  // asleep: not one bit moves
  EXPECT_EQ(parked.x, world.Truck(1).pose.x);
  EXPECT_EQ(parked.theta, world.Truck(1).pose.theta);
  world.SetCommand(1, {0.5, 0.0});
  world.Step(2.0);
  EXPECT_TRUE(TruckAwake(world));
  // 2 s at up to 0.5 m/s after the 0.15 s lag: well over half a metre.
  EXPECT_GT(std::hypot(world.Truck(1).pose.x - parked.x, world.Truck(1).pose.y - parked.y), 0.6);
}

TEST(SimWorld, SameConfigSameTrajectoryToTheBit) {
  const config::ScenarioConfig scenario = Scenario({Robot(1, 0, 0), Robot(2, -0.8, 0.3, 0.2)});
  SimWorld a(scenario), b(scenario);
  for (int k = 0; k < 300; ++k) {
    const controllers::VelocityCommand c1{0.4, 0.3 * std::sin(0.05 * k)}, c2{0.5, -0.2};
    a.SetCommand(1, c1);
    b.SetCommand(1, c1);
    a.SetCommand(2, c2);
    b.SetCommand(2, c2);
    a.Step(0.05);
    b.Step(0.05);
  }
  for (int r = 1; r <= 2; ++r) {
    EXPECT_EQ(a.Truck(r).pose.x, b.Truck(r).pose.x);
    EXPECT_EQ(a.Truck(r).pose.y, b.Truck(r).pose.y);
    EXPECT_EQ(a.Truck(r).pose.theta, b.Truck(r).pose.theta);
  }
  EXPECT_EQ(a.steps(), 300 * 25);
}

TEST(SimWorld, BadInputIsAnErrorNotAnAbort) {
  config::ScenarioConfig scenario = Scenario({Robot(1, 0, 0)});
  config::ObstacleConfig polygon;
  polygon.type = config::ObstacleType::kPolygon;
  polygon.vertices = {{0, 0}, {1, 0}, {2, 0}};  // collinear: Box2D would assert
  scenario.obstacles.push_back(polygon);
  EXPECT_THROW(SimWorld{scenario}, std::invalid_argument);
  SimWorld world(Scenario({Robot(1, 0, 0)}));
  world.SetCommand(1, {std::nan(""), 1.0});  // a stop
  world.Step(1.0);
  EXPECT_EQ(0.0, world.Truck(1).pose.x);
  EXPECT_THROW(world.Step(-1.0), std::invalid_argument);
  EXPECT_THROW(world.SetCommand(2, {}), std::out_of_range);
}

}  // namespace
}  // namespace omniform::sim
