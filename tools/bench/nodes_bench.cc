// The 3-robot paper scenario (configs/paper_switching.yaml) with rendering,
// lockstep, in one process, exactly as `formation_sim --inproc` runs it: a
// memq:// Bus, a SimulatedClock driven by SIM.CLOCK, one nodes::RobotNode per
// robot, and the sim::SimulatorAgent with an OmniRenderer as its
// FrameRenderer. ours_us is wall µs per simulated second, peer_us is real
// time (1e6 µs per simulated second), so ratio is the real-time factor
// (the target is >= 20).
//
// The answer checked: the run reaches its duration with every tick answered
// (no missed lockstep command, no handler error); a deadline passing would
// make the figure meaningless.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <future>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/benchmark.h"
#include "omniform/agents/bus.h"
#include "omniform/agents/clock.h"
#include "omniform/config/scenario_config.h"
#include "omniform/nodes/robot_node.h"
#include "omniform/sim/omni_renderer.h"
#include "omniform/sim/parallel_for.h"
#include "omniform/sim/simulator_agent.h"

namespace omniform::bench {
namespace {

constexpr double kSimulatedSeconds = 10.0;
constexpr int kRuns = 3;

// The repository's configs/ folder: this file is tools/bench/nodes_bench.cc,
// compiled with its absolute path.
std::string PaperConfigPath() {
  std::string here = __FILE__;
  const std::string tail = "tools/bench/nodes_bench.cc";
  if (here.size() >= tail.size() && here.compare(here.size() - tail.size(), tail.size(), tail) == 0) {
    return here.substr(0, here.size() - tail.size()) + "configs/paper_switching.yaml";
  }
  return "configs/paper_switching.yaml";
}

struct RunFigures {
  double wall_seconds = 0.0;
  sim::SimulatorStats stats;
  uint64_t handler_errors = 0;
};

RunFigures RunPaperScenario(const config::ScenarioConfig& scenario) {
  agents::Bus bus("memq://");
  agents::WallClock wall_clock;
  agents::SimulatedClock sim_clock;
  bus.DriveClock(&sim_clock);
  sim::OmniRenderer renderer(scenario);
  std::vector<std::unique_ptr<nodes::RobotNode>> robot_nodes;
  for (int r = 1; r <= static_cast<int>(scenario.robots.size()); ++r) {
    robot_nodes.push_back(std::make_unique<nodes::RobotNode>(bus, sim_clock, wall_clock, scenario, r));
  }
  std::promise<void> finished;
  std::future<void> done = finished.get_future();
  sim::SimulatorAgent simulator(
      bus, wall_clock, scenario,
      [&renderer](int robot, const sim::SimWorld& world, omniform_msgs::frame_t* frame) -> int8_t {
        const sim::RenderResult result = renderer.Render(robot, world, world.steps(), frame);
        return sim::FrameCorruptionCode(result.corruption);
      },
      [&finished] { finished.set_value(); });
  bus.Start();
  for (auto& node : robot_nodes) node->Start();
  const auto start = std::chrono::steady_clock::now();
  simulator.Start();
  done.wait();
  RunFigures figures;
  figures.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  simulator.Stop();
  for (auto& node : robot_nodes) node->Stop();
  bus.Stop();
  figures.stats = simulator.stats();
  figures.handler_errors = simulator.handler_errors();
  for (const auto& node : robot_nodes) figures.handler_errors += node->HandlerErrors();
  return figures;
}

// One tick's three frames of the paper scene, rendered by the simulator
// agent's pool of two threads (ours) and one after the other (peer); the
// bytes must be the same. Wall µs per tick, best of several rounds.
Result TickRendering(const config::ScenarioConfig& scenario) {
  sim::SimWorld world(scenario);
  world.Step(1.0);  // the trucks a little into the run
  sim::OmniRenderer renderer(scenario);
  const int robots = world.robot_count();
  std::vector<omniform_msgs::frame_t> parallel(static_cast<size_t>(robots)), serial(parallel.size());
  sim::ParallelFor pool(2);
  auto render = [&](std::vector<omniform_msgs::frame_t>& frames, int64_t tick, int r) {
    renderer.Render(r + 1, world, tick, &frames[static_cast<size_t>(r)]);
  };
  double ours = 1e30, peer = 1e30;
  for (int round = 0; round < 5; ++round) {
    constexpr int kTicks = 20;
    auto start = std::chrono::steady_clock::now();
    for (int64_t tick = 0; tick < kTicks; ++tick) pool.Run(robots, [&](int r) { render(parallel, tick, r); });
    ours = std::min(ours, std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count() /
                              kTicks);
    start = std::chrono::steady_clock::now();
    for (int64_t tick = 0; tick < kTicks; ++tick) {
      for (int r = 0; r < robots; ++r) render(serial, tick, r);
    }
    peer = std::min(peer, std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start).count() /
                              kTicks);
    for (int r = 0; r < robots; ++r) {
      if (parallel[static_cast<size_t>(r)].data != serial[static_cast<size_t>(r)].data) {
        throw std::runtime_error("tick rendering: the pool's frame of robot " + std::to_string(r + 1) +
                                 " differs from the serial one");
      }
    }
  }
  return {"paper_tick_render_3_frames", ours, peer, "the same 3 frames rendered one after the other",
          "wall us per tick: 3 published 640x480 frames of the paper scene by the simulator's pool of 2 threads"};
}

std::vector<Result> NodesBenchmarks() {
  config::ScenarioConfig scenario = config::LoadScenarioConfig(PaperConfigPath());
  scenario.run.duration = kSimulatedSeconds;
  config::ValidateScenarioConfig(scenario);
  // The median of three runs: one run is half a second of wall time, and a
  // shared machine's hiccups move a single one by ±15 %.
  std::vector<double> walls;
  for (int run = 0; run < kRuns; ++run) {
    const RunFigures figures = RunPaperScenario(scenario);
    const auto expected_ticks = static_cast<int64_t>(std::llround(kSimulatedSeconds / scenario.run.control_period));
    uint64_t missed = 0;
    for (uint64_t m : figures.stats.missed_commands) missed += m;
    if (figures.stats.ticks != expected_ticks || missed != 0 || figures.handler_errors != 0) {
      throw std::runtime_error("paper scenario: " + std::to_string(figures.stats.ticks) + " of " +
                               std::to_string(expected_ticks) + " ticks, " + std::to_string(missed) +
                               " missed commands, " + std::to_string(figures.handler_errors) + " handler errors");
    }
    walls.push_back(figures.wall_seconds);
  }
  std::sort(walls.begin(), walls.end());
  const double ours = walls[walls.size() / 2] * 1e6 / kSimulatedSeconds;
  char spread[64];
  std::snprintf(spread, sizeof(spread), "(fastest %.1fx, slowest %.1fx)", kSimulatedSeconds / walls.front(),
                kSimulatedSeconds / walls.back());
  return {TickRendering(scenario),
          {"paper_scenario_inproc", ours, 1e6, "real time",
           "wall us per simulated second, configs/paper_switching.yaml, 3 robots rendered, lockstep, one process, " +
               std::to_string(static_cast<int>(kSimulatedSeconds)) + " s simulated, median of " +
               std::to_string(kRuns) + " runs " + spread + "; ratio = real-time factor"}};
}

const Registrar kRegistrar("nodes", NodesBenchmarks);

}  // namespace
}  // namespace omniform::bench
