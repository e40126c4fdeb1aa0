#pragma once
// The results of a seed sweep (formation_sweep; DESIGN.md "Contract of the
// tools"): one scenario run once per seed, each run's metrics JSON
// (run_metrics.h) read back and flattened, then written as
//
//   sweep.json  { "scenario": str, "config": str, "first_seed": int,
//                 "corruption": num (formation_sweep --corruption only),
//                 "seeds": [int], "runs_total": int, "successes": int,
//                 "runs_failed_to_run": int, "success_fraction": num,
//                 "runs": [ { "seed": int, "ran": bool, "wall_s": num,
//                             "error": str (ran = 0 only),
//                             …every key of the run's metrics, flattened } ] }
//   sweep.csv   one row per seed: seed,ran,wall_s,error, then every flattened
//               key seen in any run (first-seen order); a value a run does not
//               have is an empty field, a boolean is 1 or 0
//   sweep.png   per follower, final_separation_error_pct and
//               formation_held_fraction against the seed (dots, the median
//               dashed, the 5 % success threshold), the success fraction in
//               the titles
//
// Flattening joins the path of a key with '_' (cv::FileStorage allows no
// '.'): a robot's keys are prefixed "R<id>_" ("R2_final_separation_error_pct",
// "R2_time_in_mode_s_SB12C"), a leader_velocity entry's
// "leader_velocity_R<follower>_", a group's its name ("collisions_robot_robot",
// "localizer_pairwise_time_s"); "scenario" (the sweep's) is left out. The
// units stay at the end of each name. success_fraction counts the runs that
// failed to run as failures. Pure but for the files named.
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace omniform::report {

/// One flattened value: a number (an int stays one in sweep.json, a boolean
/// of the metrics, kMetricsBooleanKeys, one too; both are 1 / 0 in sweep.csv
/// and `number`) or a string.
struct SweepValue {
  bool is_text = false;
  bool is_integer = false;
  bool is_boolean = false;
  double number = 0.0;
  std::string text;
};

struct SweepRun {
  int seed = 0;
  bool ran = false;    ///< the child exited 0 and its metrics JSON was read
  std::string error;   ///< why it did not run (exit code, signal, timeout, no metrics)
  double wall_s = 0.0;  ///< [s] wall time of the child
  std::optional<bool> success;  ///< the metrics' verdict
  std::string verdict;
  std::vector<std::pair<std::string, SweepValue>> values;  ///< flattened, in the file's order
  /// The numeric per-robot keys of each follower (a robot with planned_excursion_s), by id,
  /// and those of its leader_velocity entry prefixed "leader_velocity_"
  /// ("leader_velocity_v_error_nominal_mean_pct").
  std::map<int, std::map<std::string, double>> followers;
};

struct SweepResults {
  std::string scenario;
  std::string config;  ///< the CONFIG path as given
  int first_seed = 0;
  std::optional<double> corruption;  ///< sensing.corruption_fraction of every run, when overridden
  std::vector<SweepRun> runs;  ///< ascending seed

  int Successes() const;
  int FailedToRun() const;
  /// Successes() / runs.size(); 0 without runs.
  double SuccessFraction() const;
};

/// Reads a run's metrics JSON into `run` (values, followers, success,
/// verdict; `ran` is left alone). False, with `*error` saying why, when the
/// file does not open or is not the metrics JSON.
bool ReadRunMetrics(const std::string& path, SweepRun* run, std::string* error);

/// The files above; each returns false when the file cannot be written.
bool WriteSweepJson(const SweepResults& results, const std::string& path);
bool WriteSweepCsv(const SweepResults& results, const std::string& path);
bool WriteSweepFigure(const SweepResults& results, const std::string& path);

/// The end-of-sweep table: per follower the median and the worst over the runs
/// of the main metrics (the tracking errors, ordinary and nominal, the
/// recovery from a restraint, the leader-velocity errors), then one line per
/// run with its success (1, 0, or "-" when it did not run) and verdict, then
/// the success fraction.
std::string SweepSummary(const SweepResults& results);

/// The median of `values` (the mean of the two middle ones for an even
/// count). Precondition: not empty.
double Median(std::vector<double> values);

}  // namespace omniform::report
