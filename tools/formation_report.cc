// formation_report LOG: the metrics, per-robot CSV, figures and video of a run
// (DESIGN.md "Contract of the tools"; include/omniform/report/ for what each
// number, column and pixel means).
//
// The run's config (scenario name, report.settle_s, gains.d_m, trucks,
// obstacles, objects, the leader's path) is --config when given, else the
// config text the simulator logged on SIM.RUN_INFO; the summary says which.
//
// Exit codes: 0 done; 1 the report is partial (the log is truncated or
// corrupt, an output could not be written, the logged config does not load,
// or a metric that applies needs a config the run does not have) — everything
// that could be read is still reported; 2 bad arguments or config, or a LOG
// that is missing or holds no LCM event.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>

#include "cli/command_line.h"
#include "omniform/config/scenario_config.h"
#include "omniform/report/csv_export.h"
#include "omniform/report/report_figures.h"
#include "omniform/report/run_log.h"
#include "omniform/report/run_metrics.h"
#include "omniform/report/run_series.h"
#include "omniform/report/run_video.h"

namespace {

const char* kKeys =
    "{@log        |       | the run's LCM log (formation_sim --log FILE)}"
    "{json        |       | write the metrics JSON to this file}"
    "{csv         |       | write robot_<i>.csv into this directory (created if missing)}"
    "{plots       |       | write the PNG figures into this directory (created if missing)}"
    "{video       |       | write the run seen from above with each robot's camera inset to this .avi (MJPG)}"
    "{video-fps   |       | frames per second of the video, (0, 240] (default: real time)}"
    "{video-every |       | a video frame every N-th control tick, N >= 1 (default 1)}"
    "{video-scale |       | size of the video, (0, 4]: 1 is 1040x720 px (default 1)}"
    "{config      |       | the run's scenario YAML (default: the config text logged on SIM.RUN_INFO)}"
    "{settle      |       | seconds excluded from the means (default: the config's report.settle_s, else 5)}"
    "{quiet       | false | no summary on stdout}";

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

/// The option's number within [low, high] (`low_open`: > low), or empty after a message on stderr.
std::optional<double> NumberOption(const omniform::cli::CommandLine& command_line, const std::string& option,
                                   double low, bool low_open, double high, const char* expected) {
  const std::string text = command_line.Get<std::string>(option);
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  const bool in_range = (low_open ? value > low : value >= low) && value <= high;
  if (end == text.c_str() || *end != '\0' || !in_range) {
    std::fprintf(stderr, "%s: --%s %s: expected %s\n", kProgram, option.c_str(), text.c_str(), expected);
    return std::nullopt;
  }
  return value;
}

/// Where the config came from, for the summary.
struct ConfigChoice {
  std::optional<omniform::config::ScenarioConfig> scenario;
  std::string source;  // "--config FILE", "SIM.RUN_INFO of LOG (...)" or "none (...)"
};

void PrintSummary(const omniform::report::RunMetrics& metrics, const std::string& config_source, bool has_faults) {
  std::printf("config: %s\n", config_source.c_str());
  std::printf("scenario %s: %.1f s", metrics.scenario.c_str(), metrics.duration_s);
  if (metrics.real_time_factor) std::printf(", real-time factor %.2f", *metrics.real_time_factor);
  if (metrics.collisions_robot_robot) std::printf(", robot-robot collisions %d", *metrics.collisions_robot_robot);
  if (metrics.collisions_robot_obstacle) std::printf(", robot-obstacle collisions %d", *metrics.collisions_robot_obstacle);
  std::printf("\n");
  if (metrics.frames_rendered) {
    std::printf("frames: %d rendered", *metrics.frames_rendered);
    if (metrics.frames_corrupted) std::printf(", %d corrupted", *metrics.frames_corrupted);
    if (metrics.frames_rejected) std::printf(", %d rejected", *metrics.frames_rejected);
    if (metrics.frames_rejected_of_corrupted_pct) {
      std::printf(" (%.1f %% of the corrupted", *metrics.frames_rejected_of_corrupted_pct);
      if (metrics.frames_clean_rejected_pct) std::printf(", %.1f %% of the clean", *metrics.frames_clean_rejected_pct);
      std::printf(")");
    }
    std::printf("\n");
  }
  if (metrics.object_contact_fraction || metrics.object_path_error_max_m) {
    std::printf("object:");
    if (metrics.object_contact_fraction) std::printf(" in contact %.1f %% of the time", 100 * *metrics.object_contact_fraction);
    if (metrics.object_path_error_max_m) std::printf(", max path error %.3f m", *metrics.object_path_error_max_m);
    std::printf("\n");
  }
  std::printf("%-6s %14s %14s %14s %9s\n", "robot", "l track [%]", "l estim. [%]", "psi track [deg]", "switches");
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
  // The verdict (run_metrics.h): its figures per follower, then what failed.
  bool header = false;
  for (const auto& robot : metrics.robots) {
    if (!robot.planned_excursion_s) continue;  // not a follower
    if (!header) {
      std::printf("%-8s %12s %12s %12s %13s\n", "follower", "held", "planned [s]", "l final [%]", "recovery [s]");
      header = true;
    }
    std::printf("R%-7d %12s %12s %12s %13s\n", robot.id, cell(robot.formation_held_fraction).c_str(),
                cell(robot.planned_excursion_s).c_str(), cell(robot.final_separation_error_pct).c_str(),
                cell(robot.longest_recovery_s).c_str());
  }
  // The config's faults (run_metrics.h): tracking outside them and the recovery from a restraint (Fig. 17).
  for (const auto& robot : metrics.robots) {
    if (!has_faults || !robot.planned_excursion_s) continue;
    std::printf("R%d outside the faults (+%.0f s): l track %s %%, psi track %s deg", robot.id,
                omniform::report::kFaultRecoveryGrace, cell(robot.separation_tracking_error_nominal_mean_pct).c_str(),
                cell(robot.bearing_tracking_error_nominal_mean_deg).c_str());
    if (robot.fault_recovery_s) {
      std::printf("; %s %.2f s after the restraint", robot.fault_recovered.value_or(false) ? "back in formation" :
                  "not back in formation by the end of the run,", *robot.fault_recovery_s);
    }
    std::printf("\n");
  }
  if (metrics.success) std::printf("verdict: %s\n", metrics.verdict.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  using namespace omniform;
  cli::CommandLine command_line(argc, argv, kKeys,
                                "formation_report: metrics, CSV, figures and video of a run's LCM log (omniform). "
                                "Usage: formation_report LOG [--json FILE] [--csv DIR] [--plots DIR] [--video FILE.avi] "
                                "[--config YAML]");
  if (!command_line.Ok()) return command_line.ExitCode();
  const std::string log_path = command_line.Positional(0);
  if (log_path.empty()) {
    std::fprintf(stderr, "%s: a LOG file is required (see --help)\n", kProgram);
    return cli::kExitBadInput;
  }

  ConfigChoice config;
  if (command_line.Has("config")) {
    const std::string path = command_line.Get<std::string>("config");
    try {
      config.scenario = config::LoadScenarioConfig(path);
      config.source = "--config " + path;
    } catch (const config::ConfigError& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return cli::kExitBadInput;
    }
  }
  std::optional<double> settle;
  if (command_line.Has("settle")) {
    settle = NumberOption(command_line, "settle", 0.0, false, 1e9, "a number of seconds >= 0");
    if (!settle) return cli::kExitBadInput;
  }
  report::VideoOptions video;
  video.path = command_line.Has("video") ? command_line.Get<std::string>("video") : "";
  if (!video.path.empty() && std::filesystem::path(video.path).extension() != ".avi") {
    std::fprintf(stderr, "%s: --video %s: expected a .avi file (MJPG)\n", kProgram, video.path.c_str());
    return cli::kExitBadInput;
  }
  if (command_line.Has("video-fps")) {
    const auto fps = NumberOption(command_line, "video-fps", 0.0, true, 240.0, "frames per second in (0, 240]");
    if (!fps) return cli::kExitBadInput;
    video.fps = *fps;
  }
  if (command_line.Has("video-every")) {
    const auto every = NumberOption(command_line, "video-every", 1.0, false, 1e6, "a whole number of ticks >= 1");
    if (!every || *every != static_cast<double>(static_cast<int>(*every))) {
      if (every) std::fprintf(stderr, "%s: --video-every: expected a whole number of ticks >= 1\n", kProgram);
      return cli::kExitBadInput;
    }
    video.every = static_cast<int>(*every);
  }
  if (command_line.Has("video-scale")) {
    const auto scale = NumberOption(command_line, "video-scale", 0.0, true, 4.0, "a scale in (0, 4]");
    if (!scale) return cli::kExitBadInput;
    video.scale = *scale;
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

  // The config: --config, else the one the simulator logged.
  if (!config.scenario && log.run_info) {
    const std::string name = log_path + ":SIM.RUN_INFO";
    try {
      config.scenario = config::LoadScenarioConfigFromString(log.run_info->config_text, name);
      config.source = "SIM.RUN_INFO of " + log_path + " (" + log.run_info->config_path + ")";
    } catch (const config::ConfigError& e) {
      std::fprintf(stderr, "%s: the config logged on SIM.RUN_INFO does not load; give --config YAML: %s\n", kProgram,
                   e.what());
      exit_code = cli::kExitRunFailed;
    }
  }
  report::ReportOptions options;
  options.scenario = std::filesystem::path(log_path).stem().string();
  if (config.scenario) {
    options = report::ReportOptionsFromConfig(*config.scenario);
  } else {
    if (config.source.empty()) config.source = std::string("none (no --config, and ") + log_path +
                                               (log.run_info ? " has a SIM.RUN_INFO that does not load)" : " has no SIM.RUN_INFO)");
    if (!log.object_truths.empty()) {
      std::fprintf(stderr,
                   "%s: object.path_error_max_m needs the run's config (the leader's path and the object's start): "
                   "give --config YAML (%s has no usable SIM.RUN_INFO); it is omitted\n",
                   kProgram, log_path.c_str());
      exit_code = cli::kExitRunFailed;
    }
  }
  if (settle) options.settle = *settle;

  const report::RunSeries series = report::BuildRunSeries(log, options.d);
  const report::RunMetrics metrics = report::ComputeRunMetrics(log, series, options);
  if (!json_path.empty() && !report::WriteMetricsJson(metrics, json_path)) {
    std::fprintf(stderr, "%s: --json %s: cannot be written\n", kProgram, json_path.c_str());
    exit_code = cli::kExitRunFailed;
  }
  try {
    if (!csv_dir.empty()) report::WriteRobotCsvFiles(series, csv_dir);
    if (!plots_dir.empty()) report::WriteReportFigures(series, options.obstacles, plots_dir, log.object_truths);
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    exit_code = cli::kExitRunFailed;
  }
  std::optional<report::VideoSummary> video_summary;
  if (!video.path.empty()) {
    try {
      video_summary = report::WriteRunVideo(log, series, options, video);
    } catch (const std::exception& e) {  // invalid_argument (nothing to show), ReportInputError, runtime_error
      std::fprintf(stderr, "%s: --video %s: %s\n", kProgram, video.path.c_str(), e.what());
      exit_code = cli::kExitRunFailed;
    }
  }
  if (!command_line.Get<bool>("quiet")) {
    PrintSummary(metrics, config.source, !options.faults.empty());
    if (video_summary) {
      std::printf("video %s: %d frames at %.2f fps; %d insets with a camera frame, %d without (%d undecodable)\n",
                  video.path.c_str(), video_summary->frames_written, video_summary->fps, video_summary->insets_shown,
                  video_summary->insets_without_frame, video_summary->frames_undecodable);
    }
  }
  return exit_code;
}
