// The scale scenarios (configs/scale_*.yaml, written by tools/gen-scale-configs)
// run as `formation_sim CONFIG --inproc --metrics FILE` runs them: a memq://
// Bus, a SimulatedClock driven by SIM.CLOCK, one nodes::RobotNode per robot
// with its agents on an agents::Executor pool (run.threads: pool, DESIGN.md
// "Live objects"), the sim::SimulatorAgent (rendering with an OmniRenderer,
// or sensing geometrically: DESIGN.md "Geometric sensing"), lockstep, and a
// report::RunLogCollector whose RunLog gives the run's metrics
// (report/run_metrics.h) at the end. Each scenario runs for a bounded
// simulated time, shorter than the config's. ours_us is wall µs per
// simulated second, peer_us is real time (1e6 µs per simulated second), so
// ratio is the real-time factor; the targets are 1 (wedge30, rendered),
// 10 (convoy100) and 1 (1 000 robots), with no collision. The unit line
// also gives the process's CPU time (all threads) per simulated second over
// the same span: what the run costs, which the machine's load does not
// change as much as it changes the wall time.
//
// The run is checked: it reaches its duration with every tick answered (no
// missed lockstep command, no handler error), or the bench fails. The
// verdict (collisions, and the report's success or its first reasons) is
// told in the unit line: over a few simulated seconds the formation is still
// settling and the report's final-error test may fail without anything
// being wrong, so it informs rather than fails the bench.
#include <sys/resource.h>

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
#include "omniform/agents/executor.h"
#include "omniform/config/scenario_config.h"
#include "omniform/nodes/robot_node.h"
#include "omniform/report/run_log_collector.h"
#include "omniform/report/run_metrics.h"
#include "omniform/report/run_series.h"
#include "omniform/sim/omni_renderer.h"
#include "omniform/sim/simulator_agent.h"

namespace omniform::bench {
namespace {

// The repository's configs/ folder: this file is tools/bench/scale_bench.cc,
// compiled with its absolute path.
std::string ConfigPath(const std::string& file) {
  std::string here = __FILE__;
  const std::string tail = "tools/bench/scale_bench.cc";
  if (here.size() >= tail.size() && here.compare(here.size() - tail.size(), tail.size(), tail) == 0) {
    return here.substr(0, here.size() - tail.size()) + "configs/" + file;
  }
  return "configs/" + file;
}

// CPU time of the whole process (every thread), user + system, in seconds.
double ProcessCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

struct ScaleRun {
  double wall_seconds = 0.0;
  double cpu_seconds = 0.0;  // of the process over the same span: what the run costs whatever the machine's load
  sim::SimulatorStats stats;
  uint64_t handler_errors = 0;
  report::RunMetrics metrics;
};

ScaleRun RunScenario(const config::ScenarioConfig& scenario) {
  agents::Bus bus("memq://");
  agents::WallClock wall_clock;
  agents::SimulatedClock sim_clock;
  bus.DriveClock(&sim_clock);
  std::vector<int> ids;
  for (const auto& robot : scenario.robots) ids.push_back(robot.id);
  report::RunLogCollector collector(bus, wall_clock, ids);
  // Declared before the nodes, so that it goes after them.
  std::unique_ptr<agents::Executor> executor;
  if (scenario.run.threads == config::ThreadMode::kPool) {
    executor = std::make_unique<agents::Executor>(
        scenario.run.pool_threads > 0 ? scenario.run.pool_threads : agents::Executor::DefaultThreads());
  }
  std::unique_ptr<sim::OmniRenderer> renderer;
  if (scenario.sensing.mode == config::SensingMode::kRendered) renderer = std::make_unique<sim::OmniRenderer>(scenario);
  std::vector<std::unique_ptr<nodes::RobotNode>> robot_nodes;
  for (int r = 1; r <= static_cast<int>(scenario.robots.size()); ++r) {
    nodes::RobotNodeOptions options;
    options.executor = executor.get();
    robot_nodes.push_back(std::make_unique<nodes::RobotNode>(bus, sim_clock, wall_clock, scenario, r, options));
  }
  sim::FrameRenderer draw;
  if (renderer) {
    sim::OmniRenderer* render = renderer.get();
    draw = [render](int robot, const sim::SimWorld& world, omniform_msgs::frame_t* frame) -> int8_t {
      return sim::FrameCorruptionCode(render->Render(robot, world, world.steps(), frame).corruption);
    };
  }
  std::promise<void> finished;
  std::future<void> done = finished.get_future();
  sim::SimulatorAgent simulator(bus, wall_clock, scenario, std::move(draw), [&finished] { finished.set_value(); });
  bus.Start();
  collector.Start();
  for (auto& node : robot_nodes) node->Start();
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = ProcessCpuSeconds();
  simulator.Start();
  done.wait();
  ScaleRun run;
  run.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.cpu_seconds = ProcessCpuSeconds() - cpu_start;
  simulator.Stop();
  for (auto& node : robot_nodes) node->Stop();
  const bool complete = collector.Drain();
  collector.Stop();
  bus.Stop();
  if (!complete) throw std::runtime_error(scenario.name + ": the metrics' last messages could not be taken in time");
  run.stats = simulator.stats();
  run.handler_errors = simulator.handler_errors();
  for (const auto& node : robot_nodes) run.handler_errors += node->HandlerErrors();
  const report::ReportOptions options = report::ReportOptionsFromConfig(scenario);
  run.metrics = report::ComputeRunMetrics(collector.log(), report::BuildRunSeries(collector.log(), options.d), options);
  return run;
}

// "collisions 0, success" or "collisions 2 (robot 1, obstacle 1), failed: <the first reasons>".
std::string Verdict(const report::RunMetrics& m) {
  const int robot_robot = m.collisions_robot_robot.value_or(0), robot_obstacle = m.collisions_robot_obstacle.value_or(0),
            robot_object = m.collisions_robot_object.value_or(0);
  std::string text = "collisions " + std::to_string(robot_robot + robot_obstacle + robot_object);
  if (robot_robot + robot_obstacle + robot_object > 0) {
    text += " (robot-robot " + std::to_string(robot_robot) + ", robot-obstacle " + std::to_string(robot_obstacle) +
            ", robot-object " + std::to_string(robot_object) + ")";
  }
  if (!m.success) return text + ", no verdict (no truth)";
  if (*m.success) return text + ", success";
  std::string reasons = m.verdict;
  constexpr size_t kLongest = 160;
  if (reasons.size() > kLongest) reasons = reasons.substr(0, kLongest) + "...";
  return text + ", " + reasons;
}

Result Scale(const std::string& name, const std::string& file, double simulated_seconds, const std::string& what) {
  config::ScenarioConfig scenario = config::LoadScenarioConfig(ConfigPath(file));
  scenario.run.duration = simulated_seconds;
  config::ValidateScenarioConfig(scenario);
  const ScaleRun run = RunScenario(scenario);
  const auto expected_ticks = static_cast<int64_t>(std::llround(simulated_seconds / scenario.run.control_period));
  uint64_t missed = 0;
  for (uint64_t m : run.stats.missed_commands) missed += m;
  if (run.stats.ticks != expected_ticks || missed != 0 || run.handler_errors != 0) {
    throw std::runtime_error(name + ": " + std::to_string(run.stats.ticks) + " of " + std::to_string(expected_ticks) +
                             " ticks, " + std::to_string(missed) + " missed commands, " +
                             std::to_string(run.handler_errors) + " handler errors");
  }
  char duration[32], cpu[64];
  std::snprintf(duration, sizeof(duration), "%g", simulated_seconds);
  std::snprintf(cpu, sizeof(cpu), "%.2f CPU s per simulated second (all threads)", run.cpu_seconds / simulated_seconds);
  return {name, run.wall_seconds * 1e6 / simulated_seconds, 1e6, "real time",
          "wall us per simulated second, configs/" + file + ", " + what + ", lockstep, one process, agents on a pool, " +
              duration + " s simulated; ratio = real-time factor; " + cpu + "; " + Verdict(run.metrics)};
}

// One group per scenario, so that `--only scale_wedge30` runs one.
const Registrar kWedge("scale_wedge30", [] {
  return std::vector<Result>{Scale("scale_wedge30", "scale_wedge30.yaml", 10.0, "30 robots rendered, two-band collars")};
});
const Registrar kConvoy("scale_convoy100", [] {
  return std::vector<Result>{
      Scale("scale_convoy100", "scale_convoy100.yaml", 30.0, "100 robots, geometric sensing")};
});
const Registrar kThousand("scale_1000", [] {
  return std::vector<Result>{Scale("scale_1000", "scale_1000.yaml", 10.0, "1000 robots, geometric sensing")};
});

}  // namespace
}  // namespace omniform::bench
