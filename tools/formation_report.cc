// formation_report LOG: the metrics, per-robot CSV and figures of a run
// (DESIGN.md "Contract of the tools"; include/omniform/report/ for what each
// number and column means).
//
// Exit codes: 0 done; 1 the report is partial (the log is truncated or
// corrupt, or an output could not be written) — everything that could be read
// is still reported; 2 bad arguments or config, or a LOG that is missing or
// holds no LCM event.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

#include "cli/command_line.h"
#include "omniform/config/scenario_config.h"
#include "omniform/report/csv_export.h"
#include "omniform/report/report_figures.h"
#include "omniform/report/run_log.h"
#include "omniform/report/run_metrics.h"
#include "omniform/report/run_series.h"

namespace {

const char* kKeys =
    "{@log    |       | the run's LCM log (formation_sim --log FILE)}"
    "{json    |       | write the metrics JSON to this file}"
    "{csv     |       | write robot_<i>.csv into this directory (created if missing)}"
    "{plots   |       | write the PNG figures into this directory (created if missing)}"
    "{config  |       | the run's scenario YAML: name, report.settle_s, gains.d_m, trucks, obstacles}"
    "{settle  |       | seconds excluded from the means (default: the config's report.settle_s, else 5)}"
    "{quiet   | false | no summary on stdout}";

constexpr const char* kProgram = "formation_report";

bool MakeDirectory(const std::string& option, const std::string& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error || !std::filesystem::is_directory(dir)) {
    std::fprintf(stderr, "%s: --%s %s: cannot create the directory%s%s\n", kProgram, option.c_str(), dir.c_str(),
                 error ? ": " : "", error ? error.message().c_str() : "");
    return false;
  }
  return true;
}

void PrintSummary(const omniform::report::RunMetrics& metrics) {
  std::printf("scenario %s: %.1f s", metrics.scenario.c_str(), metrics.duration_s);
  if (metrics.real_time_factor) std::printf(", real-time factor %.2f", *metrics.real_time_factor);
  if (metrics.collisions_robot_robot) std::printf(", robot-robot collisions %d", *metrics.collisions_robot_robot);
  if (metrics.collisions_robot_obstacle) std::printf(", robot-obstacle collisions %d", *metrics.collisions_robot_obstacle);
  std::printf("\n%-6s %14s %14s %14s %9s\n", "robot", "l track [%]", "l estim. [%]", "psi track [deg]", "switches");
  const auto cell = [](const std::optional<double>& v) {
    char text[32];
    std::snprintf(text, sizeof(text), v ? "%.2f" : "-", v ? *v : 0.0);
    return std::string(text);
  };
  for (const auto& robot : metrics.robots) {
    std::printf("R%-5d %14s %14s %14s %9s\n", robot.id, cell(robot.separation_tracking_error_mean_pct).c_str(),
                cell(robot.separation_estimate_error_mean_pct).c_str(),
                cell(robot.bearing_tracking_error_mean_deg).c_str(),
                robot.mode_switches ? std::to_string(*robot.mode_switches).c_str() : "-");
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace omniform;
  cli::CommandLine command_line(argc, argv, kKeys,
                                "formation_report: metrics, CSV and figures of a run's LCM log (omniform). Usage: "
                                "formation_report LOG [--json FILE] [--csv DIR] [--plots DIR] [--config YAML]");
  if (!command_line.Ok()) return command_line.ExitCode();
  const std::string log_path = command_line.Positional(0);
  if (log_path.empty()) {
    std::fprintf(stderr, "%s: a LOG file is required (see --help)\n", kProgram);
    return cli::kExitBadInput;
  }

  report::ReportOptions options;
  options.scenario = std::filesystem::path(log_path).stem().string();
  if (command_line.Has("config")) {
    try {
      options = report::ReportOptionsFromConfig(config::LoadScenarioConfig(command_line.Get<std::string>("config")));
    } catch (const config::ConfigError& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return cli::kExitBadInput;
    }
  }
  if (command_line.Has("settle")) {
    const std::string text = command_line.Get<std::string>("settle");
    char* end = nullptr;
    const double settle = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0' || !(settle >= 0)) {
      std::fprintf(stderr, "%s: --settle %s: expected a number of seconds >= 0\n", kProgram, text.c_str());
      return cli::kExitBadInput;
    }
    options.settle = settle;
  }
  const std::string json_path = command_line.Has("json") ? command_line.Get<std::string>("json") : "";
  const std::string csv_dir = command_line.Has("csv") ? command_line.Get<std::string>("csv") : "";
  const std::string plots_dir = command_line.Has("plots") ? command_line.Get<std::string>("plots") : "";
  if ((!csv_dir.empty() && !MakeDirectory("csv", csv_dir)) || (!plots_dir.empty() && !MakeDirectory("plots", plots_dir))) {
    return cli::kExitBadInput;
  }

  report::RunLog log;
  try {
    log = report::ReadRunLog(log_path);
  } catch (const report::ReportInputError& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return cli::kExitBadInput;
  }
  int exit_code = cli::kExitOk;
  if (!log.Complete()) {
    std::fprintf(stderr, "%s: %s is damaged; the report covers the %lld events that could be read\n", kProgram,
                 log_path.c_str(), static_cast<long long>(log.events_read));
    for (const std::string& problem : log.problems) std::fprintf(stderr, "  %s: %s\n", log_path.c_str(), problem.c_str());
    for (const auto& [channel, count] : log.rejected_by_channel) {
      std::fprintf(stderr, "  %s: %lld malformed messages on %s rejected\n", log_path.c_str(),
                   static_cast<long long>(count), channel.c_str());
    }
    exit_code = cli::kExitRunFailed;
  }

  const report::RunSeries series = report::BuildRunSeries(log, options.d);
  const report::RunMetrics metrics = report::ComputeRunMetrics(log, series, options);
  if (!json_path.empty() && !report::WriteMetricsJson(metrics, json_path)) {
    std::fprintf(stderr, "%s: --json %s: cannot be written\n", kProgram, json_path.c_str());
    exit_code = cli::kExitRunFailed;
  }
  try {
    if (!csv_dir.empty()) report::WriteRobotCsvFiles(series, csv_dir);
    if (!plots_dir.empty()) report::WriteReportFigures(series, options.obstacles, plots_dir);
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    exit_code = cli::kExitRunFailed;
  }
  if (!command_line.Get<bool>("quiet")) PrintSummary(metrics);
  return exit_code;
}
