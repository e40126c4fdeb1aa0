// The simulator's two hot loops against their peers, same run, same scene:
//  - physics: robot-steps per second of our trucks (drive impulses + Box2D)
//    against bare Box2D stepping the same bodies with no truck model;
//  - rendering: one 640x480 omni frame, 3 robots and 5 obstacles, against
//    the per-pixel ray-cast reference of the same scene (whose image must
//    be identical).
#include <box2d/box2d.h>

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "bench/benchmark.h"
#include "omniform/sim/omni_renderer.h"
#include "omniform/sim/sim_world.h"

namespace omniform::bench {
namespace {

using Steady = std::chrono::steady_clock;

config::ScenarioConfig Grid(int robots) {
  config::ScenarioConfig scenario;
  scenario.run.physics_step = 0.002;
  const int side = static_cast<int>(std::ceil(std::sqrt(robots)));
  for (int i = 0; i < robots; ++i) {
    config::RobotConfig robot;
    robot.id = i + 1;
    robot.start = {1.5 * (i % side), 1.5 * (i / side), 0.1 * i};
    scenario.robots.push_back(robot);
  }
  return scenario;
}

double Seconds(Steady::time_point since) { return std::chrono::duration<double>(Steady::now() - since).count(); }

// Bare Box2D: the same bodies, only world.Step.
double BareBox2dMicrosPerRobotStep(const config::ScenarioConfig& scenario, int steps) {
  b2World world(b2Vec2(0.0f, 0.0f));
  for (const config::RobotConfig& robot : scenario.robots) {
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.position.Set(static_cast<float>(robot.start.x), static_cast<float>(robot.start.y));
    def.bullet = true;
    b2Body* body = world.CreateBody(&def);
    b2PolygonShape box;
    box.SetAsBox(0.25f, 0.15f);
    body->CreateFixture(&box, 20.0f);
    body->SetLinearVelocity(b2Vec2(0.3f, 0.0f));
  }
  const auto start = Steady::now();
  for (int k = 0; k < steps; ++k) world.Step(0.002f, 8, 3);
  return Seconds(start) * 1e6 / (static_cast<double>(steps) * static_cast<double>(scenario.robots.size()));
}

double OursMicrosPerRobotStep(const config::ScenarioConfig& scenario, int steps) {
  sim::SimWorld world(scenario);
  for (int r = 1; r <= world.robot_count(); ++r) world.SetCommand(r, {0.3, 0.2});
  const auto start = Steady::now();
  world.Step(steps * scenario.run.physics_step);
  return Seconds(start) * 1e6 / (static_cast<double>(steps) * static_cast<double>(scenario.robots.size()));
}

std::vector<Result> SimBenchmarks() {
  std::vector<Result> results;
  for (const auto& [robots, steps] : {std::pair{3, 20000}, {100, 2000}, {1000, 250}}) {
    const config::ScenarioConfig scenario = Grid(robots);
    double ours = 1e30, peer = 1e30;
    for (int round = 0; round < 3; ++round) {
      peer = std::min(peer, BareBox2dMicrosPerRobotStep(scenario, steps));
      ours = std::min(ours, OursMicrosPerRobotStep(scenario, steps));
    }
    results.push_back({"physics_robot_step_" + std::to_string(robots), ours, peer,
                       "bare Box2D 2.4 world.Step, same bodies, no truck model",
                       "us per robot per 2 ms physics step (real-time factor of 1000 trucks: " +
                           std::to_string(robots == 1000 ? 2000.0 / (ours * 1000.0) : 0.0) + ")"});
  }
  // The renderer: the paper-like scene.
  config::ScenarioConfig scenario = Grid(3);
  const char* names[] = {"red", "green", "blue"};
  for (int i = 0; i < 3; ++i) {
    config::ColorConfig color;
    color.name = names[i];
    color.yuv = {90 + 20 * i, 60 + 60 * i, 200 - 60 * i};
    scenario.colors.push_back(color);
    scenario.robots[static_cast<size_t>(i)].color = names[i];
  }
  for (int k = 0; k < 5; ++k) {
    config::ObstacleConfig box;
    box.type = config::ObstacleType::kBox;
    box.x = -1.0 + 1.2 * k;
    box.y = 3.0 - 0.4 * k;
    box.length = 0.5;
    box.width = 0.4;
    box.theta = 0.3 * k;
    scenario.obstacles.push_back(box);
  }
  sim::SimWorld world(scenario);
  sim::OmniRenderer fast(scenario, {false, true, false});
  sim::OmniRenderer reference(scenario, {false, true, true});
  cv::Mat a, b;
  fast.RenderYuv(1, world, &a);
  reference.RenderYuv(1, world, &b);
  cv::Mat diff;
  cv::absdiff(a.reshape(1), b.reshape(1), diff);
  if (cv::countNonZero(diff) != 0) throw std::runtime_error("renderer and reference disagree");
  double ours = 1e30, peer = 1e30;
  for (int round = 0; round < 3; ++round) {
    auto start = Steady::now();
    for (int k = 0; k < 20; ++k) fast.RenderYuv(1 + k % 3, world, &a);
    ours = std::min(ours, Seconds(start) * 1e6 / 20);
    start = Steady::now();
    for (int k = 0; k < 2; ++k) reference.RenderYuv(1 + k % 3, world, &b);
    peer = std::min(peer, Seconds(start) * 1e6 / 2);
  }
  results.push_back({"render_clean_frame", ours, peer, "per-pixel ray cast of the same scene (identical image)",
                     "us per 640x480 frame, 3 robots, 5 obstacles, clean"});
  // The whole frame as published: noise, corruption draw, YUYV packing.
  omniform_msgs::frame_t frame{};
  sim::OmniRenderer published(scenario);
  auto start = Steady::now();
  for (int k = 0; k < 20; ++k) published.Render(1 + k % 3, world, k, &frame);
  const double full = Seconds(start) * 1e6 / 20;
  results.push_back({"render_published_frame", full, peer, "per-pixel ray cast of the same scene (clean)",
                     "us per 640x480 YUYV frame with noise and corruption"});
  return results;
}

const Registrar kRegistrar("sim", SimBenchmarks);

}  // namespace
}  // namespace omniform::bench
