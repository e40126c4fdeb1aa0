// The simulator's two hot loops against their peers, same run, same scene:
//  - physics: robot-steps per second of our trucks (drive impulses + Box2D)
//    against bare Box2D stepping the same bodies with no truck model;
//  - rendering: one 640x480 omni frame, 3 robots and 5 obstacles, against
//    the per-pixel ray-cast reference of the same scene (whose image must
//    be identical).
#include <box2d/box2d.h>

#include <ctime>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "bench/benchmark.h"
#include "omniform/sim/omni_renderer.h"
#include "omniform/sim/sim_world.h"

namespace omniform::bench {
namespace {


// The step a swarm of hundreds of trucks should run at (sim_world.h): 10
// physics steps per 50 ms control period instead of 25.
constexpr double kSwarmPhysicsStep = 0.005;

config::ScenarioConfig Grid(int robots, double physics_step = 0.002) {
  config::ScenarioConfig scenario;
  scenario.run.physics_step = physics_step;
  const int side = static_cast<int>(std::ceil(std::sqrt(robots)));
  for (int i = 0; i < robots; ++i) {
    config::RobotConfig robot;
    robot.id = i + 1;
    robot.start = {1.5 * (i % side), 1.5 * (i / side), 0.1 * i};
    scenario.robots.push_back(robot);
  }
  return scenario;
}

// Every figure here is single-threaded: it is timed on the CPU clock of the
// benchmarking thread, so that other work on a shared machine (preempting
// this thread) does not count; on an idle core it equals wall time.
double ThreadCpuSeconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}
struct CpuTimer {
  double start = ThreadCpuSeconds();
};
double Seconds(const CpuTimer& since) { return ThreadCpuSeconds() - since.start; }

// Bare Box2D: the same bodies at the same step, only world.Step. Returns the
// bodies that ended awake (all of them: they keep moving, as ours do).
double BareBox2dMicrosPerRobotStep(const config::ScenarioConfig& scenario, int steps, int* awake) {
  b2World world(b2Vec2(0.0f, 0.0f));
  for (const config::RobotConfig& robot : scenario.robots) {
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.position.Set(static_cast<float>(robot.start.x), static_cast<float>(robot.start.y));
    def.angle = static_cast<float>(robot.start.theta);
    def.bullet = true;
    b2Body* body = world.CreateBody(&def);
    b2PolygonShape box;
    box.SetAsBox(static_cast<float>(robot.truck.length / 2), static_cast<float>(robot.truck.width / 2));
    body->CreateFixture(&box, static_cast<float>(robot.truck.mass / (robot.truck.length * robot.truck.width)));
    body->SetLinearVelocity(b2Vec2(0.3f, 0.0f));
  }
  const auto step = static_cast<float>(scenario.run.physics_step);
  const CpuTimer start;
  for (int k = 0; k < steps; ++k) world.Step(step, 8, 3);
  const double us = Seconds(start) * 1e6 / (static_cast<double>(steps) * static_cast<double>(scenario.robots.size()));
  *awake = 0;
  for (const b2Body* b = world.GetBodyList(); b != nullptr; b = b->GetNext()) *awake += b->IsAwake() ? 1 : 0;
  return us;
}

double OursMicrosPerRobotStep(const config::ScenarioConfig& scenario, int steps, int* awake) {
  sim::SimWorld world(scenario);
  for (int r = 1; r <= world.robot_count(); ++r) world.SetCommand(r, {0.3, 0.2});
  const CpuTimer start;
  world.Step(steps * scenario.run.physics_step);
  const double us = Seconds(start) * 1e6 / (static_cast<double>(steps) * static_cast<double>(scenario.robots.size()));
  *awake = 0;
  for (const b2Body* b = world.world().GetBodyList(); b != nullptr; b = b->GetNext()) *awake += b->IsAwake() ? 1 : 0;
  return us;
}

Result PhysicsResult(int robots, int steps, double physics_step) {
  const config::ScenarioConfig scenario = Grid(robots, physics_step);
  double ours = 1e30, peer = 1e30;
  int ours_awake = 0, peer_awake = 0;
  for (int round = 0; round < 5; ++round) {
    peer = std::min(peer, BareBox2dMicrosPerRobotStep(scenario, steps, &peer_awake));
    ours = std::min(ours, OursMicrosPerRobotStep(scenario, steps, &ours_awake));
  }
  // The same work on both sides: every truck moving (none asleep) at the end.
  if (ours_awake != robots || peer_awake != robots) {
    throw std::runtime_error("physics bench: " + std::to_string(ours_awake) + " / " + std::to_string(peer_awake) +
                             " of " + std::to_string(robots) + " bodies awake");
  }
  const int step_ms = static_cast<int>(std::lround(physics_step * 1000));
  char note[160];
  std::snprintf(note, sizeof note, "us per robot per %d ms physics step; %d trucks run %.1fx real time (peer %.1fx)",
                step_ms, robots, physics_step * 1e6 / (ours * robots), physics_step * 1e6 / (peer * robots));
  return {"physics_robot_step_" + std::to_string(robots) + (step_ms == 2 ? "" : "_at_" + std::to_string(step_ms) + "ms"),
          ours, peer, "bare Box2D 2.4 world.Step, same bodies, same step, no truck model", note};
}

std::vector<Result> SimBenchmarks() {
  std::vector<Result> results;
  for (const auto& [robots, steps] : {std::pair{3, 20000}, {100, 2000}, {1000, 250}}) {
    results.push_back(PhysicsResult(robots, steps, 0.002));
  }
  // 1000 trucks at the step a swarm should use: the 10x target.
  results.push_back(PhysicsResult(1000, 200, kSwarmPhysicsStep));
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
    CpuTimer start;
    for (int k = 0; k < 20; ++k) fast.RenderYuv(1 + k % 3, world, &a);
    ours = std::min(ours, Seconds(start) * 1e6 / 20);
    start = CpuTimer();
    for (int k = 0; k < 2; ++k) reference.RenderYuv(1 + k % 3, world, &b);
    peer = std::min(peer, Seconds(start) * 1e6 / 2);
  }
  results.push_back({"render_clean_frame", ours, peer, "per-pixel ray cast of the same scene (identical image)",
                     "us per 640x480 frame, 3 robots, 5 obstacles, clean"});
  // The whole frame as published: noise, corruption (15-20 % of frames by
  // default, each kind its own cost), YUYV packing; the mean over 60 ticks.
  omniform_msgs::frame_t frame{};
  sim::OmniRenderer published(scenario);
  double full = 1e30;
  for (int round = 0; round < 3; ++round) {
    CpuTimer start;
    for (int k = 0; k < 60; ++k) published.Render(1 + k % 3, world, k, &frame);
    full = std::min(full, Seconds(start) * 1e6 / 60);
  }
  results.push_back({"render_published_frame", full, peer, "per-pixel ray cast of the same scene (clean)",
                     "us per 640x480 YUYV frame with noise and corruption"});
  return results;
}

const Registrar kRegistrar("sim", SimBenchmarks);

}  // namespace
}  // namespace omniform::bench
