// formation_node --robot I CONFIG: one robot's agents in one process
// (DESIGN.md "Processes and data flow").
//
// It validates the whole config (exit 2 on any error, before a thread
// starts), joins the bus at --lcm-url and runs robot I's agents
// (nodes/robot_node.h: perception, estimation, control, heartbeat) against
// whatever publishes R<I>.IMAGE — formation_sim, or the bridge on a truck —
// and, with --log, records every channel.
// --threads per_agent|pool and --pool-threads N override the config's
// run.threads and run.pool_threads (cli/thread_selection.h).
//
// Exit codes: 0 done (duration reached, SIGINT or SIGTERM), 1 an agent failed,
// 2 bad arguments or config.
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "cli/command_line.h"
#include "cli/robot_scenario.h"
#include "cli/thread_selection.h"
#include "omniform/agents/bus.h"
#include "omniform/agents/clock.h"
#include "omniform/agents/executor.h"
#include "omniform/agents/log_recorder.h"
#include "omniform/agents/process.h"
#include "omniform/config/scenario_config.h"
#include "omniform/nodes/robot_node.h"
#include "omniform/nodes/run_watchers.h"

namespace {

const char* kKeys =
    "{@config   |        | scenario YAML (see configs/README.md)}"
    "{robot     |        | robot number I, 1..n}"
    "{lcm-url   | memq:// | LCM URL: memq:// (one process), udpm://239.255.76.67:7667?ttl=0 (LAN)}"
    "{log       |        | record every channel to this LCM log file}"
    "{duration  | -1     | stop after S seconds of wall time (default: run until SIGINT/SIGTERM)}"
    "{clock     | sim    | the run's clock: sim (driven by SIM.CLOCK) or wall}"
    "{quiet     | false  | no status lines}"
    "{stay      | false  | with --clock sim: keep running when the simulator ends the run (default: exit 0 with it)}";

}  // namespace

int main(int argc, char** argv) {
  using namespace omniform;
  agents::BlockTerminationSignals();
  cli::CommandLine command_line(argc, argv, std::string(kKeys) + cli::kThreadKeys,
                                "formation_node: one robot's agents (omniform). Usage: "
                                "formation_node --robot I CONFIG [options]");
  if (!command_line.Ok()) return command_line.ExitCode();
  const std::string config_path = command_line.Positional(0);
  const bool quiet = command_line.Get<bool>("quiet");
  const std::string clock_name = command_line.Get<std::string>("clock");
  const double duration = command_line.Get<double>("duration");
  if (config_path.empty()) {
    std::fprintf(stderr, "formation_node: a CONFIG file is required (see --help)\n");
    return cli::kExitBadInput;
  }
  if (!command_line.Has("robot")) {
    std::fprintf(stderr, "formation_node: --robot I is required (see --help)\n");
    return cli::kExitBadInput;
  }
  const int robot = command_line.Get<int>("robot");
  if (clock_name != "sim" && clock_name != "wall") {
    std::fprintf(stderr, "formation_node: --clock %s: expected sim or wall\n", clock_name.c_str());
    return cli::kExitBadInput;
  }

  std::optional<config::ScenarioConfig> loaded = cli::LoadRobotScenario("formation_node", config_path, robot);
  if (!loaded) return cli::kExitBadInput;
  if (!cli::ApplyThreadOptions("formation_node", command_line, &loaded->run)) return cli::kExitBadInput;
  const config::ScenarioConfig& scenario = *loaded;

  std::unique_ptr<agents::Bus> bus;
  try {
    bus = std::make_unique<agents::Bus>(command_line.Get<std::string>("lcm-url"));
  } catch (const agents::BusError& e) {
    std::fprintf(stderr, "formation_node: --lcm-url: %s\n", e.what());
    return cli::kExitBadInput;
  }
  agents::WallClock wall_clock;
  agents::SimulatedClock sim_clock;
  agents::Clock& run_clock = clock_name == "sim" ? static_cast<agents::Clock&>(sim_clock) : wall_clock;
  if (clock_name == "sim") bus->DriveClock(&sim_clock);

  std::unique_ptr<agents::LogRecorder> recorder;
  if (command_line.Has("log")) {
    try {
      recorder = std::make_unique<agents::LogRecorder>(*bus, wall_clock, command_line.Get<std::string>("log"));
    } catch (const agents::BusError& e) {
      std::fprintf(stderr, "formation_node: --log: %s\n", e.what());
      return cli::kExitBadInput;
    }
  }
  // run.threads: pool — the robot's agents share a fixed pool of workers
  // (DESIGN.md "Live objects"); declared before the node, so that it goes after it.
  std::unique_ptr<agents::Executor> executor;
  if (scenario.run.threads == config::ThreadMode::kPool) {
    executor = std::make_unique<agents::Executor>(
        scenario.run.pool_threads > 0 ? scenario.run.pool_threads : agents::Executor::DefaultThreads());
  }
  std::unique_ptr<nodes::RobotNode> node;
  try {
    nodes::RobotNodeOptions node_options;
    node_options.executor = executor.get();
    node = std::make_unique<nodes::RobotNode>(*bus, run_clock, wall_clock, scenario, robot, node_options);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "formation_node: %s: %s\n", config_path.c_str(), e.what());
    return cli::kExitBadInput;
  }

  std::unique_ptr<nodes::SimulationEndWatcher> end_watcher;
  if (clock_name == "sim" && !command_line.Get<bool>("stay")) {
    end_watcher = std::make_unique<nodes::SimulationEndWatcher>(*bus, wall_clock);
  }
  bus->Start();
  if (recorder) recorder->Start();
  node->Start();
  if (end_watcher) end_watcher->Start();
  if (!quiet) {
    std::string names;
    for (const std::string& name : node->AgentNames()) names += (names.empty() ? "" : ", ") + name;
    const std::string threads = executor ? " (on a pool of " + std::to_string(executor->threads()) + " threads)" : "";
    std::fprintf(stderr, "formation_node: robot %d of '%s' (%zu robots) on %s, %s clock; agents%s: %s%s\n", robot,
                 scenario.name.c_str(), scenario.robots.size(), bus->url().c_str(), clock_name.c_str(), threads.c_str(),
                 names.c_str(), recorder ? "; log recorder" : "");
  }

  const agents::ExitRequest request = agents::WaitForExit(duration);
  // Producers first, then the recorder, so that the log holds the last words.
  if (end_watcher) end_watcher->Stop();
  node->Stop();
  if (recorder) {
    // Everything already published is written before the log is closed.
    if (!recorder->Drain()) std::fprintf(stderr, "formation_node: --log: the log's last messages could not be written in time\n");
    recorder->Stop();
  }
  bus->Stop();
  if (!quiet) {
    std::fprintf(stderr, "formation_node: stopped (%s); %llu handler errors", request.reason.c_str(),
                 static_cast<unsigned long long>(node->HandlerErrors()));
    if (recorder) {
      std::fprintf(stderr, "; log %s: %llu messages written, %llu dropped, %llu write errors",
                   recorder->path().c_str(), static_cast<unsigned long long>(recorder->written()),
                   static_cast<unsigned long long>(recorder->dropped()),
                   static_cast<unsigned long long>(recorder->write_errors()));
    }
    std::fprintf(stderr, "; %llu malformed messages rejected\n",
                 static_cast<unsigned long long>(bus->decode_counters().TotalRejected()));
  }
  return request.exit_code;
}
