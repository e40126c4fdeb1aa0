// formation_replay LOG: re-runs perception, estimation and control on a
// run's logged frames, as fast as the nodes answer, and reports where the new
// outputs differ from the logged ones (DESIGN.md "Contract of the tools";
// include/omniform/replay/ for how a tick is fed and what is compared). A
// lockstep run replayed gives bit-identical commands: this is the regression
// test for perception and control.
//
//   formation_replay LOG [--config FILE] [--robots 2,3] [--json FILE]
//                    [--max-ticks N] [--timeout S] [--quiet]
//
// Exit codes: 0 every replayed output is bit for bit the logged one, on a
// complete log — or, on a log whose frames were JPEG-encoded for the log
// while the robots saw them raw (not comparable bit for bit, DESIGN.md "Logs
// and replay"), every tick was answered; 1 outputs differ, a node did not
// answer, or the log is unreadable, truncated or corrupt (what could be
// replayed is reported); 2 bad arguments or config (a missing LOG file among them).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "cli/command_line.h"
#include "omniform/config/config_error.h"
#include "omniform/config/scenario_config.h"
#include "omniform/replay/log_event_reader.h"
#include "omniform/replay/logged_run.h"
#include "omniform/replay/output_comparison.h"
#include "omniform/replay/replay_summary.h"
#include "omniform/replay/run_replayer.h"

namespace {

const char* kKeys =
    "{@log      |       | the run's LCM log (formation_sim --log FILE)}"
    "{config    |       | the scenario YAML (default: the config text the log's SIM.RUN_INFO carries)}"
    "{robots    |       | robots to re-run, e.g. 2,3 (default all); the others' logged outputs are the inputs}"
    "{json      |       | write the diff summary as JSON to this file}"
    "{max-ticks | 0     | replay at most this many ticks (0: all)}"
    "{timeout   | 10    | wall seconds to wait for a robot's CMD of a tick before calling it unanswered (a robot with 3 unanswered ticks is not waited for again)}"
    "{quiet     | false | no progress line and no per-channel table}";

constexpr const char* kProgram = "formation_replay";

/// "2,3" → {2, 3}; false (with `error` set) for anything else.
bool ParseRobots(const std::string& text, int robot_count, std::vector<int>* robots, std::string* error) {
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    size_t used = 0;
    int robot = 0;
    try {
      robot = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size()) {
      *error = "'" + item + "' is not a robot number";
      return false;
    }
    if (robot < 1 || robot > robot_count) {
      *error = "robot " + item + " is not in the scenario (robots 1.." + std::to_string(robot_count) + ")";
      return false;
    }
    robots->push_back(robot);
  }
  if (robots->empty()) *error = "expected a comma-separated list of robot numbers, e.g. 2,3";
  return !robots->empty();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace omniform;
  cli::CommandLine command_line(argc, argv, kKeys,
                                "formation_replay: re-runs perception, estimation and control on a log's frames and "
                                "diffs the outputs (omniform). Usage: formation_replay LOG [options]");
  if (!command_line.Ok()) return command_line.ExitCode();
  const std::string log_path = command_line.Positional(0);
  if (log_path.empty()) {
    std::fprintf(stderr, "%s: a LOG file is required (see --help)\n", kProgram);
    return cli::kExitBadInput;
  }
  std::error_code error;
  if (!std::filesystem::exists(log_path, error)) {
    std::fprintf(stderr, "%s: %s: no such file\n", kProgram, log_path.c_str());
    return cli::kExitBadInput;
  }
  const bool quiet = command_line.Get<bool>("quiet");
  const int max_ticks = command_line.Get<int>("max-ticks");
  const double timeout = command_line.Get<double>("timeout");
  if (max_ticks < 0) {
    std::fprintf(stderr, "%s: --max-ticks %d: expected a count >= 0 (0: all)\n", kProgram, max_ticks);
    return cli::kExitBadInput;
  }
  if (!(timeout > 0)) {
    std::fprintf(stderr, "%s: --timeout %g: expected seconds > 0\n", kProgram, timeout);
    return cli::kExitBadInput;
  }

  replay::LoggedRun log;
  try {
    log = replay::ReadLoggedRun(log_path);
  } catch (const replay::LogReadError& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return cli::kExitRunFailed;
  }

  config::ScenarioConfig scenario;
  std::string config_source;
  try {
    if (command_line.Has("config")) {
      config_source = command_line.Get<std::string>("config");
      scenario = config::LoadScenarioConfig(config_source);
    } else if (log.run_info) {
      config_source = "SIM.RUN_INFO";
      scenario = config::LoadScenarioConfigFromString(
          log.run_info->config_text, log_path + " SIM.RUN_INFO (" + log.run_info->config_path + ")");
    } else {
      std::fprintf(stderr, "%s: %s holds no SIM.RUN_INFO to take the scenario from: pass --config FILE\n", kProgram,
                   log_path.c_str());
      return cli::kExitBadInput;
    }
    if (log.run_info) {
      // What formation_sim ran after --seed and --duration.
      scenario.run.seed = static_cast<int>(log.run_info->seed);
      scenario.run.duration = log.run_info->duration_s;
    }
    config::ValidateScenarioConfig(scenario);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return cli::kExitBadInput;
  }
  if (log.run_info && log.run_info->time_mode != "lockstep" && !quiet) {
    std::fprintf(stderr, "%s: the run was %s, not lockstep: its agents answered on the wall clock, so the replay "
                 "need not be bit-identical\n", kProgram, log.run_info->time_mode.c_str());
  }

  replay::ReplayOptions options;
  options.max_ticks = max_ticks;
  options.answer_timeout_s = timeout;
  if (command_line.Has("robots")) {
    std::string reason;
    if (!ParseRobots(command_line.Get<std::string>("robots"), static_cast<int>(scenario.robots.size()),
                     &options.robots, &reason)) {
      std::fprintf(stderr, "%s: --robots: %s\n", kProgram, reason.c_str());
      return cli::kExitBadInput;
    }
  }
  auto last_progress = std::chrono::steady_clock::now();
  if (!quiet) {
    options.progress = [&](int64_t done, int64_t total) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last_progress < std::chrono::seconds(2)) return;
      last_progress = now;
      std::fprintf(stderr, "%s: tick %lld of %lld\n", kProgram, static_cast<long long>(done),
                   static_cast<long long>(total));
    };
  }

  replay::ReplayResult result;
  try {
    result = replay::ReplayRun(log, scenario, options);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s: %s: %s\n", kProgram, config_source.c_str(), e.what());
    return cli::kExitBadInput;
  }
  const std::vector<replay::ChannelDiff> diffs = replay::CompareOutputs(log.outputs, result.outputs, result.scope);
  const replay::ReplaySummary summary = replay::Summarize(log, result, diffs, scenario.name, config_source);
  const std::string text = replay::FormatSummary(summary, !quiet);
  std::fputs(text.c_str(), stdout);
  if (command_line.Has("json") && !replay::WriteSummaryJson(summary, command_line.Get<std::string>("json"))) {
    std::fprintf(stderr, "%s: --json %s: cannot be written\n", kProgram, command_line.Get<std::string>("json").c_str());
    return cli::kExitRunFailed;
  }
  return summary.Passed() ? cli::kExitOk : cli::kExitRunFailed;
}
