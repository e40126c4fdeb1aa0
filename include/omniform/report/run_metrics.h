#pragma once
// The metrics of a run (DESIGN.md "Contract of the tools", formation_report
// --json): one number per figure of the paper, from the series of
// run_series.h. A metric that does not apply to the run (no follower, no
// estimate, no localizer, no config for the obstacles) is left empty and
// omitted from the JSON, never written as zero.
//
// Definitions. Means are over the rows (truth samples, one per control tick)
// with t ≥ settle and, for a robot with several leaders, over its leaders too:
//   separation_tracking_error_mean_pct  100 · |l − l_des| / l_des          (Figs. 15, 17)
//   separation_estimate_error_mean_pct  100 · |l_est − l| / l              (paper: 3.2, 5.5 %)
//   bearing_tracking_error_mean_deg     |wrap(ψ − ψ_des)| in degrees         (Fig. 17)
//   time_in_mode_s                      time in each mode within [settle, end]  (Fig. 12)
//   mode_switches                       changes of mode over the whole run
//   localizer time_s                    time in triangulation / pair-wise mode within [settle, end];
//   localizer range_error_mean_pct      100 · mean |d̂_ab − d_ab| / d_ab over pairs and samples
//   leader_velocity v_error_mean_pct    100 · mean|v̂ − v| / mean|v| over the follower's
//                                       estimates of all its leaders (Fig. 16); ω likewise. A ratio of
//                                       means, because v and ω cross zero; omitted when mean|v| or
//                                       mean|ω| is below 1e-3 (a straight line has no ω to be wrong about)
//   collisions                          onsets of contact over the whole run (collision_counter.h);
//                                       robot_obstacle only when the obstacles are known (a config)
//   frames rendered / rejected          R<i>.IMAGE messages / DETECTIONS with frame_rejected, whole run;
//                                       frames corrupted is not in the log (frame_t carries no flag)
// Units in the names: s, pct (per cent), deg.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "omniform/config/scenario_config.h"
#include "omniform/report/collision_counter.h"
#include "omniform/report/run_log.h"
#include "omniform/report/run_series.h"

namespace omniform::report {

/// What the report needs beyond the log; defaults when there is no config.
struct ReportOptions {
  std::string scenario;          ///< the metrics' "scenario"
  double settle = 5.0;           ///< [s] report.settle_s, ≥ 0
  double d = 0.1;                ///< [m] gains.d, > 0
  std::map<int, Footprint> footprints;  ///< by robot id; default Footprint otherwise
  std::vector<config::ObstacleConfig> obstacles;
  bool obstacles_known = false;  ///< the obstacles come from the run's config
};

/// scenario, report.settle_s, gains.d, each truck's footprint and the
/// obstacles of the run's config.
ReportOptions ReportOptionsFromConfig(const config::ScenarioConfig& scenario);

struct RobotMetrics {
  int id = 0;
  std::optional<double> separation_tracking_error_mean_pct;
  std::optional<double> separation_estimate_error_mean_pct;
  std::optional<double> bearing_tracking_error_mean_deg;
  std::optional<int> mode_switches;              ///< only for a robot with R<i>.MODE
  std::map<std::string, double> time_in_mode_s;  ///< empty without R<i>.MODE
};

struct LocalizerModeMetrics {
  double time_s = 0.0;
  std::optional<double> range_error_mean_pct;
};

struct LeaderVelocityMetrics {
  int follower = 0;
  std::optional<double> v_error_mean_pct;
  std::optional<double> omega_error_mean_pct;
};

struct RunMetrics {
  std::string scenario;
  double duration_s = 0.0;
  std::optional<double> real_time_factor;
  std::optional<int> collisions_robot_robot;
  std::optional<int> collisions_robot_obstacle;
  std::optional<int> frames_rendered;
  std::optional<int> frames_corrupted;  ///< never set from a log today (see above)
  std::optional<int> frames_rejected;
  std::vector<RobotMetrics> robots;
  std::optional<LocalizerModeMetrics> triangulation;
  std::optional<LocalizerModeMetrics> pairwise;
  std::vector<LeaderVelocityMetrics> leader_velocity;
};

/// Throws std::invalid_argument for settle < 0 or d ≤ 0.
RunMetrics ComputeRunMetrics(const RunLog& log, const RunSeries& series, const ReportOptions& options);

/// Writes `metrics` as the contract's JSON with cv::FileStorage. Empty
/// optionals (and empty groups) are omitted. cv::FileStorage allows keys of
/// [A-Za-z0-9_ -] only: any other character of a mode name is written as '_'
/// ("formation/SBC" -> "formation_SBC"). Returns false when the file
/// cannot be written.
bool WriteMetricsJson(const RunMetrics& metrics, const std::string& path);

}  // namespace omniform::report
