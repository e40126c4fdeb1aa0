#include "omniform/report/run_metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <set>
#include <stdexcept>
#include <utility>

#include "omniform/controllers/config_adapters.h"
#include "omniform/controllers/controller_types.h"
#include "omniform/report/lyapunov_monitor.h"
#include "omniform/report/object_path.h"

namespace omniform::report {

namespace {

constexpr double kRadiansToDegrees = 57.29577951308232;
constexpr double kMinMeanMagnitude = 1e-3;  // m/s or rad/s: below it a relative error is meaningless
// [s] round-off of a row's time against a fault's bounds: utimes are whole µs.
constexpr double kTimeTolerance = 1e-7;

/// A running mean that stays empty until it has a sample.
class Mean {
 public:
  void Add(double value) {
    sum_ += value;
    ++count_;
  }
  std::optional<double> Get(double scale = 1.0) const {
    if (count_ == 0) return std::nullopt;
    return scale * sum_ / static_cast<double>(count_);
  }
  double Sum() const { return sum_; }
  int Count() const { return count_; }

 private:
  double sum_ = 0.0;
  int count_ = 0;
};

/// The last '/'-separated component of a mode name ("formation/SBC" -> "SBC").
std::string Leaf(const std::string& mode) {
  const size_t slash = mode.rfind('/');
  return slash == std::string::npos ? mode : mode.substr(slash + 1);
}

/// Whether `t` [s] is nominal (run_metrics.h): at or after `settle` and
/// outside [start, end + kFaultRecoveryGrace) of every fault.
bool IsNominal(double t, double settle, const std::vector<config::FaultConfig>& faults) {
  if (t < settle) return false;
  return std::none_of(faults.begin(), faults.end(), [t](const config::FaultConfig& fault) {
    return t >= fault.start - kTimeTolerance && t < fault.end + kFaultRecoveryGrace - kTimeTolerance;
  });
}

/// [s] the times of the formation changes: every TEAM.FORMATION whose seq or
/// shape differs from the one before it (in time order; the first is none).
std::vector<FormationChange> FormationChangesOf(const RunLog& log, int64_t start_utime) {
  std::vector<const omniform_msgs::formation_t*> sorted;
  for (const auto& formation : log.formations) sorted.push_back(&formation);
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto* a, const auto* b) { return a->utime < b->utime; });
  std::vector<FormationChange> changes;
  for (size_t k = 1; k < sorted.size(); ++k) {
    if (sorted[k]->seq != sorted[k - 1]->seq || sorted[k]->shape != sorted[k - 1]->shape) {
      changes.push_back({1e-6 * static_cast<double>(sorted[k]->utime - start_utime), sorted[k]->shape});
    }
  }
  return changes;
}

std::vector<double> FormationChangeTimes(const RunLog& log, int64_t start_utime) {
  std::vector<double> times;
  for (const FormationChange& change : FormationChangesOf(log, start_utime)) times.push_back(change.t);
  return times;
}

/// The stability monitor's counts of each follower (lyapunov_monitor.h).
void MeasureLyapunov(const RunSeries& series, RunMetrics* metrics) {
  for (const FollowerLyapunov& monitor : MonitorLyapunov(series)) {
    for (RobotMetrics& robot : metrics->robots) {
      if (robot.id != monitor.id) continue;
      robot.lyapunov_switches_judged = monitor.judged;
      robot.lyapunov_switches_at_formation_change = monitor.at_formation_change;
      robot.lyapunov_rises_at_switches = monitor.rises;
      robot.lyapunov_rises_in_obstacles = monitor.rises_in_obstacles;
      robot.lyapunov_rises_outside_obstacles = monitor.rises_outside_obstacles;
      robot.lyapunov_largest_rise_outside_obstacles = monitor.largest_rise_outside_obstacles;
      robot.obstacle_encounters = static_cast<int>(monitor.encounters.size());
      robot.obstacle_encounter_switches_max = monitor.encounter_switches_max;
    }
  }
}

/// Whether the edge's controller holds ψ (SB_ijC, eqs. 2–3; the dilation's
/// SB12B123, eqs. 15–16). SS_ijC (eqs. 20–21) and SD_ijoC (eqs. 12–13) hold
/// separations only: ψ_ij is then measured in a leader's frame that turns
/// with that leader, and drifts while the shape, fixed by its separations,
/// is held. An edge of unknown controller is held to its ψ.
bool ControlsBearing(const std::optional<int8_t>& controller) {
  using Edge = omniform_msgs::formation_edge_t;
  return !controller || (*controller != Edge::CONTROLLER_SSC && *controller != Edge::CONTROLLER_SDOC);
}

/// The row's relative separation errors |l − l_des| / l_des, one per leader in
/// force (an edge of the formation then in force, i.e. a desired l); empty
/// when a leader in force has no truth at the row, or none is in force.
std::vector<double> SeparationErrors(const RobotRow& row, bool* bearings_held) {
  std::vector<double> errors;
  *bearings_held = true;
  for (const LeaderSample& leader : row.leaders) {
    if (!leader.separation_desired || !(*leader.separation_desired > 0)) continue;
    if (!leader.separation) return {};
    errors.push_back(std::abs(*leader.separation - *leader.separation_desired) / *leader.separation_desired);
    if (leader.bearing_desired && ControlsBearing(leader.controller) &&
        (!leader.bearing || std::abs(controllers::WrapAngle(*leader.bearing - *leader.bearing_desired)) > kHeldBearing)) {
      *bearings_held = false;
    }
  }
  return errors;
}

/// formation_held_fraction, planned_excursion_s, final_separation_error_pct and
/// longest_recovery_s of a follower (run_metrics.h).
void MeasureVerdictOf(const RobotSeries& robot, const std::vector<double>& formation_changes, double settle,
                      double duration, RobotMetrics* metrics) {
  double held = 0.0, measured = 0.0, planned = 0.0;
  Mean final_error;
  const double final_from = duration - kFinalWindow;
  for (size_t k = 0; k < robot.rows.size(); ++k) {
    const RobotRow& row = robot.rows[k];
    bool bearings_held = true;
    const std::vector<double> errors = SeparationErrors(row, &bearings_held);
    if (row.t >= final_from) {
      for (const double error : errors) final_error.Add(error);
    }
    if (row.t < settle) continue;
    const double next = k + 1 < robot.rows.size() ? robot.rows[k + 1].t : duration;
    const double weight = std::clamp(next - row.t, 0.0, kMaxSampleAge);
    const bool after_change = std::any_of(formation_changes.begin(), formation_changes.end(), [&](double change) {
      return row.t >= change && row.t < change + kFormationChangeGrace;
    });
    if (IsObstacleAvoidanceMode(row.mode) || after_change) {
      planned += weight;
      continue;
    }
    if (errors.empty()) continue;  // not measured
    measured += weight;
    const bool separations_held = std::all_of(errors.begin(), errors.end(),
                                              [](double error) { return error <= kHeldSeparationFraction; });
    if (separations_held && bearings_held) held += weight;
  }
  if (measured > 0) metrics->formation_held_fraction = held / measured;
  metrics->planned_excursion_s = planned;
  metrics->final_separation_error_pct = final_error.Get(100.0);
  double reversing = 0.0;
  for (size_t k = 0; k < robot.rows.size(); ++k) {
    const double next = k + 1 < robot.rows.size() ? robot.rows[k + 1].t : duration;
    if (robot.rows[k].v < -kReversingSpeed) reversing += std::clamp(next - robot.rows[k].t, 0.0, kMaxSampleAge);
  }
  metrics->reversing_s = reversing;
  if (robot.has_modes) {
    // Consecutive intervals in either recovery mode are one stretch. The
    // AutonNavig the follower starts in, before it has estimated a leader,
    // is its acquisition when a formation mode follows it.
    double longest = 0.0, stretch_start = 0.0, acquisition = 0.0;
    bool in_stretch = false, acquiring = true;
    for (const ModeInterval& interval : robot.modes) {
      if (acquiring && Leaf(interval.mode) == "AutonNavig") {
        acquisition = interval.end - robot.modes.front().start;
        continue;
      }
      if (acquiring && !IsRecoveryMode(interval.mode)) {
        acquiring = false;
        metrics->acquisition_s = acquisition;
      }
      if (!IsRecoveryMode(interval.mode)) {
        in_stretch = false;
        continue;
      }
      if (acquiring) {
        // CollisionRecovery before any formation mode: the start-up stretch is recovery after all.
        acquiring = false;
        in_stretch = true;
        stretch_start = robot.modes.front().start;
      }
      if (!in_stretch) stretch_start = interval.start;
      in_stretch = true;
      longest = std::max(longest, interval.end - stretch_start);
    }
    if (acquiring) longest = std::max(longest, acquisition);  // it never acquired a leader
    metrics->longest_recovery_s = longest;
  }
}

/// The first row t_r ≥ `end` from which the follower stays within
/// kHeldSeparationFraction of every desired separation for kRecoveryHold
/// (run_metrics.h, fault_recovery_s); empty when there is none in the run.
std::optional<double> RecoveredAt(const RobotSeries& robot, double end) {
  std::optional<double> streak_start;
  double previous = -1.0;
  for (const RobotRow& row : robot.rows) {
    if (row.t < end - kTimeTolerance) continue;
    bool bearings_held = true;  // unused: recovery is judged on the separations (Fig. 17's l)
    const std::vector<double> errors = SeparationErrors(row, &bearings_held);
    const bool within = !errors.empty() && std::all_of(errors.begin(), errors.end(), [](double error) {
      return error <= kHeldSeparationFraction;
    });
    // A gap in the truth breaks the streak: the follower was not seen to stay.
    if (!within || (streak_start && row.t - previous > kMaxSampleAge)) streak_start.reset();
    previous = row.t;
    if (!within) continue;
    if (!streak_start) streak_start = row.t;
    if (row.t - *streak_start >= kRecoveryHold - kTimeTolerance) return streak_start;
  }
  return std::nullopt;
}

/// fault_recovery_s and fault_recovered of a follower (run_metrics.h). Returns
/// the ends [s] of the restraints it did not come back from that the verdict
/// judges: those that ended kFaultRecoveryGrace + kRecoveryHold or more before
/// the end of the run.
std::vector<double> MeasureFaultRecoveryOf(const RobotSeries& robot, const std::vector<config::FaultConfig>& faults,
                                           double duration, RobotMetrics* metrics) {
  std::vector<double> judged_unrecovered;
  for (const config::FaultConfig& fault : faults) {
    const auto& leaders = robot.leaders;
    const bool of_robot_or_leader =
        fault.robot == robot.id || std::find(leaders.begin(), leaders.end(), fault.robot) != leaders.end();
    if (fault.type != config::FaultType::kRestrain || !of_robot_or_leader) continue;
    if (fault.end > duration + kTimeTolerance) continue;  // not over within the run
    const std::optional<double> recovered_at = RecoveredAt(robot, fault.end);
    const double recovery = std::max(0.0, recovered_at.value_or(duration) - fault.end);
    metrics->fault_recovery_s = std::max(metrics->fault_recovery_s.value_or(0.0), recovery);
    metrics->fault_recovered = metrics->fault_recovered.value_or(true) && recovered_at.has_value();
    if (!recovered_at && duration - fault.end >= kFaultRecoveryGrace + kRecoveryHold - kTimeTolerance) {
      judged_unrecovered.push_back(fault.end);
    }
  }
  return judged_unrecovered;
}

std::string Format(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f", value);
  return text;
}

}  // namespace

std::string ComposeVerdict(const std::vector<std::string>& failures) {
  if (failures.empty()) return "success";
  std::string verdict = "failed: ";
  const size_t named = std::min(failures.size(), kVerdictFailures);
  for (size_t k = 0; k < named; ++k) verdict += (k > 0 ? "; " : "") + failures[k];
  if (failures.size() > named) verdict += "; and " + std::to_string(failures.size() - named) + " more";
  return verdict;
}

namespace {

/// The grasp of a carried object over the final window (run_metrics.h): the
/// fraction of a carried object's SIM.OBJECT_TRUTH samples with t ≥ duration −
/// kFinalWindow whose contact_robots hold `robot` and every one of its leaders,
/// for the object it holds best; empty when no carried object has a sample there.
std::optional<double> FinalGraspFractionOf(const RunLog& log, const RunSeries& series, const ReportOptions& options,
                                           const RobotSeries& robot) {
  const double final_from = series.duration - kFinalWindow;
  std::map<int, std::pair<int, int>> samples;  // by object: (samples, samples in which it is held)
  for (const omniform_msgs::object_truth_t& object : log.object_truths) {
    if (object.object < 0 || static_cast<size_t>(object.object) >= options.objects.size()) continue;
    if (!options.objects[static_cast<size_t>(object.object)].carried) continue;
    if (1e-6 * static_cast<double>(object.utime - series.start_utime) < final_from) continue;
    const std::set<int> touched(object.contact_robots.begin(), object.contact_robots.end());
    const bool held = touched.count(robot.id) != 0 &&
                      std::all_of(robot.leaders.begin(), robot.leaders.end(),
                                  [&](int leader) { return touched.count(leader) != 0; });
    auto& [count, held_count] = samples[object.object];
    ++count;
    held_count += held ? 1 : 0;
  }
  std::optional<double> best;
  for (const auto& [object, counts] : samples) {
    best = std::max(best.value_or(0.0), static_cast<double>(counts.second) / counts.first);
  }
  return best;
}

/// success and verdict (run_metrics.h) from the metrics already computed;
/// `final_grasp` by follower id (FinalGraspFractionOf), for the followers that have one.
void JudgeRun(const RunSeries& series, const std::map<int, std::vector<double>>& unrecovered_faults,
              const std::map<int, double>& final_grasp, RunMetrics* metrics) {
  if (series.robots.empty()) return;
  std::vector<std::string> failures;
  if (metrics->collisions_robot_robot.value_or(0) > 0) {
    failures.push_back("collisions robot_robot " + std::to_string(*metrics->collisions_robot_robot));
  }
  if (metrics->collisions_robot_obstacle.value_or(0) > 0) {
    failures.push_back("collisions robot_obstacle " + std::to_string(*metrics->collisions_robot_obstacle));
  }
  if (metrics->collisions_robot_object.value_or(0) > 0) {
    failures.push_back("collisions robot_object " + std::to_string(*metrics->collisions_robot_object));
  }
  for (size_t k = 0; k < series.robots.size(); ++k) {
    if (series.robots[k].leaders.empty()) continue;
    const RobotMetrics& robot = metrics->robots[k];
    const std::string name = "R" + std::to_string(robot.id) + " ";
    if (!robot.final_separation_error_pct) {
      failures.push_back(name + "final_separation_error_pct unknown (no separation to a leader in force in the last " +
                         Format(kFinalWindow) + " s)");
    } else if (*robot.final_separation_error_pct > kSuccessMaxFinalSeparationErrorPct) {
      // A follower that holds a carried object against its leaders stands
      // where the object puts it: its desired place is inside the object.
      const auto grasp = final_grasp.find(robot.id);
      if (grasp == final_grasp.end()) {
        failures.push_back(name + "final_separation_error_pct " + Format(*robot.final_separation_error_pct) + " > " +
                           Format(kSuccessMaxFinalSeparationErrorPct));
      } else if (grasp->second < kSuccessMinFinalGraspFraction) {
        failures.push_back(name + "final_separation_error_pct " + Format(*robot.final_separation_error_pct) + " > " +
                           Format(kSuccessMaxFinalSeparationErrorPct) + " and the carried object held " +
                           Format(grasp->second) + " of the last " + Format(kFinalWindow) + " s < " +
                           Format(kSuccessMinFinalGraspFraction));
      }
    }
    if (robot.longest_recovery_s && *robot.longest_recovery_s > kSuccessMaxRecovery) {
      failures.push_back(name + "longest_recovery_s " + Format(*robot.longest_recovery_s) + " > " +
                         Format(kSuccessMaxRecovery));
    }
    const auto unrecovered = unrecovered_faults.find(robot.id);
    if (unrecovered == unrecovered_faults.end()) continue;
    for (const double end : unrecovered->second) {
      failures.push_back(name + "not back in formation after the restraint that ended at " + Format(end) + " s");
    }
  }
  metrics->success = failures.empty();
  metrics->verdict = ComposeVerdict(failures);
}

/// separation_error_moving_signed_mean_pct (run_metrics.h): robot 1's speed
/// at a row is that of its latest row at or before it.
void MeasureMovingSeparationOf(const RobotSeries& robot, const std::map<double, double>& leader_speed, double settle,
                               RobotMetrics* metrics) {
  Mean signed_error;
  for (const RobotRow& row : robot.rows) {
    if (row.t < settle) continue;
    auto at = leader_speed.upper_bound(row.t);
    if (at == leader_speed.begin()) continue;
    if (std::prev(at)->second < kMovingSpeed) continue;
    for (const LeaderSample& leader : row.leaders) {
      if (leader.separation && leader.separation_desired && *leader.separation_desired > 0) {
        signed_error.Add((*leader.separation - *leader.separation_desired) / *leader.separation_desired);
      }
    }
  }
  metrics->separation_error_moving_signed_mean_pct = signed_error.Get(100.0);
}

RobotMetrics RobotMetricsOf(const RobotSeries& robot, const ReportOptions& options, double duration) {
  const double settle = options.settle;
  RobotMetrics metrics;
  metrics.id = robot.id;
  Mean tracking, estimate, bearing, nominal_tracking, nominal_bearing;
  for (const RobotRow& row : robot.rows) {
    if (row.t < settle) continue;
    const bool nominal = IsNominal(row.t, settle, options.faults);
    for (const LeaderSample& leader : row.leaders) {
      if (leader.separation && leader.separation_desired && *leader.separation_desired > 0) {
        const double error = std::abs(*leader.separation - *leader.separation_desired) / *leader.separation_desired;
        tracking.Add(error);
        if (nominal) nominal_tracking.Add(error);
      }
      if (leader.bearing && leader.bearing_desired) {
        const double error = std::abs(controllers::WrapAngle(*leader.bearing - *leader.bearing_desired));
        bearing.Add(error);
        if (nominal) nominal_bearing.Add(error);
      }
      if (leader.separation && leader.separation_estimate && *leader.separation > 0) {
        estimate.Add(std::abs(*leader.separation_estimate - *leader.separation) / *leader.separation);
      }
    }
  }
  metrics.separation_tracking_error_mean_pct = tracking.Get(100.0);
  metrics.separation_estimate_error_mean_pct = estimate.Get(100.0);
  metrics.bearing_tracking_error_mean_deg = bearing.Get(kRadiansToDegrees);
  metrics.separation_tracking_error_nominal_mean_pct = nominal_tracking.Get(100.0);
  metrics.bearing_tracking_error_nominal_mean_deg = nominal_bearing.Get(kRadiansToDegrees);
  if (robot.has_modes) {
    metrics.mode_switches = robot.mode_switches;
    for (const ModeInterval& interval : robot.modes) {
      const double start = std::max(interval.start, settle);
      const double end = std::min(interval.end, duration);
      if (end > start) metrics.time_in_mode_s[interval.mode] += end - start;
    }
  }
  return metrics;
}

/// 100 · mean|estimate − truth| / mean|truth| of one of v, ω (a ratio of means).
class RelativeError {
 public:
  void Add(double estimate, double truth) {
    error_.Add(std::abs(estimate - truth));
    truth_.Add(std::abs(truth));
  }
  /// Empty without samples or when mean|truth| < kMinMeanMagnitude.
  std::optional<double> GetPct() const {
    if (truth_.Count() == 0 || *truth_.Get() < kMinMeanMagnitude) return std::nullopt;
    return 100.0 * error_.Sum() / truth_.Sum();
  }

 private:
  Mean error_, truth_;
};

LeaderVelocityMetrics LeaderVelocityMetricsOf(int follower, const std::vector<LeaderVelocitySeries>& all,
                                              const ReportOptions& options) {
  RelativeError v, omega, nominal_v, nominal_omega;
  for (const LeaderVelocitySeries& series : all) {
    if (series.follower != follower) continue;
    for (const LeaderVelocitySample& s : series.samples) {
      if (s.t < options.settle) continue;
      v.Add(s.v_estimate, s.v_true);
      omega.Add(s.omega_estimate, s.omega_true);
      if (!IsNominal(s.t, options.settle, options.faults)) continue;
      nominal_v.Add(s.v_estimate, s.v_true);
      nominal_omega.Add(s.omega_estimate, s.omega_true);
    }
  }
  LeaderVelocityMetrics metrics;
  metrics.follower = follower;
  metrics.v_error_mean_pct = v.GetPct();
  metrics.omega_error_mean_pct = omega.GetPct();
  metrics.v_error_nominal_mean_pct = nominal_v.GetPct();
  metrics.omega_error_nominal_mean_pct = nominal_omega.GetPct();
  return metrics;
}

std::optional<LocalizerModeMetrics> LocalizerMetricsOf(const std::vector<LocalizerSample>& samples, int mode,
                                                       double settle) {
  bool seen = false;
  LocalizerModeMetrics metrics;
  Mean error;
  for (const LocalizerSample& s : samples) {
    if (s.mode != mode) continue;
    seen = true;
    const double end = s.t + s.duration;
    if (end > settle) metrics.time_s += end - std::max(s.t, settle);
    if (s.t >= settle && s.range_error_fraction) error.Add(*s.range_error_fraction);
  }
  if (!seen) return std::nullopt;
  metrics.range_error_mean_pct = error.Get(100.0);
  return metrics;
}

void CountCollisions(const RunLog& log, const ReportOptions& options, RunMetrics* metrics) {
  std::map<int64_t, std::map<int, controllers::Pose>> by_time;
  for (const auto& truth : log.truths) by_time[truth.utime][truth.robot] = {truth.x, truth.y, truth.theta};
  if (by_time.empty()) return;
  CollisionCounter counter(options.footprints, options.obstacles_known ? options.obstacles
                                                                       : std::vector<config::ObstacleConfig>{});
  size_t robots = 0;
  for (const auto& [utime, poses] : by_time) {
    counter.Observe(poses);
    robots = std::max(robots, poses.size());
  }
  if (robots >= 2) metrics->collisions_robot_robot = counter.counts().robot_robot;
  if (options.obstacles_known) metrics->collisions_robot_obstacle = counter.counts().robot_obstacle;
}

/// rendered / corrupted from the truth (or rendered from the frames), rejected
/// from the detections, and the rejected shares of corrupted and clean frames.
void CountFrames(const RunLog& log, RunMetrics* metrics) {
  using Truth = omniform_msgs::pose_truth_t;
  std::map<std::pair<int, int64_t>, bool> corrupted_by_tick;  // (robot, tick) of a published frame
  int rendered = 0, corrupted = 0;
  for (const Truth& truth : log.truths) {
    if (truth.frame_corruption == Truth::FRAME_NONE) continue;
    ++rendered;
    const bool is_corrupted = truth.frame_corruption >= Truth::FRAME_TEARING;
    corrupted += is_corrupted ? 1 : 0;
    corrupted_by_tick[{truth.robot, truth.tick}] = is_corrupted;
  }
  if (rendered > 0) {
    metrics->frames_rendered = rendered;
    metrics->frames_corrupted = corrupted;
  } else if (!log.frames.empty()) {
    metrics->frames_rendered = static_cast<int>(log.frames.size());
  }
  if (log.detections.empty()) return;
  int rejected = 0;
  int corrupted_seen = 0, corrupted_rejected = 0, clean_seen = 0, clean_rejected = 0;
  for (const DetectionsRecord& d : log.detections) {
    rejected += d.frame_rejected ? 1 : 0;
    const auto it = corrupted_by_tick.find({d.robot, d.tick});
    if (it == corrupted_by_tick.end()) continue;
    (it->second ? corrupted_seen : clean_seen) += 1;
    (it->second ? corrupted_rejected : clean_rejected) += d.frame_rejected ? 1 : 0;
  }
  metrics->frames_rejected = rejected;
  if (corrupted_seen > 0) metrics->frames_rejected_of_corrupted_pct = 100.0 * corrupted_rejected / corrupted_seen;
  if (clean_seen > 0) metrics->frames_clean_rejected_pct = 100.0 * clean_rejected / clean_seen;
}

/// contact_fraction and contact_all_fraction (t ≥ settle), path_error_max_m
/// (whole run) of SIM.OBJECT_TRUTH, and the onsets of contact with objects the
/// team does not carry (collisions robot_object).
void MeasureObjects(const RunLog& log, const RunSeries& series, const ReportOptions& options, RunMetrics* metrics) {
  int after_settle = 0, in_contact = 0, all_in_contact = 0;
  std::optional<double> path_error_max;
  std::set<int> team;  // every robot of the run (its truth, else its footprint)
  for (const RobotSeries& robot : series.robots) team.insert(robot.id);
  if (team.empty()) {
    for (const auto& [id, footprint] : options.footprints) team.insert(id);
  }
  std::map<std::pair<int, int>, bool> touching;  // (object, robot) of an object not carried
  int robot_object = 0;
  for (const omniform_msgs::object_truth_t& object : log.object_truths) {
    const double t = 1e-6 * static_cast<double>(object.utime - series.start_utime);
    const std::set<int> touched(object.contact_robots.begin(), object.contact_robots.end());
    if (t >= options.settle) {
      ++after_settle;
      in_contact += object.in_contact ? 1 : 0;
      all_in_contact += !team.empty() && std::includes(touched.begin(), touched.end(), team.begin(), team.end()) ? 1 : 0;
    }
    const bool known = object.object >= 0 && static_cast<size_t>(object.object) < options.objects.size();
    if (known && !options.objects[static_cast<size_t>(object.object)].carried) {
      for (const int robot : team) {
        bool& was = touching[{object.object, robot}];
        const bool now = touched.count(robot) != 0;
        robot_object += now && !was ? 1 : 0;
        was = now;
      }
    }
    if (object.object < 0 || static_cast<size_t>(object.object) >= options.object_paths.size()) continue;
    const auto& path = options.object_paths[static_cast<size_t>(object.object)];
    if (path.empty()) continue;
    const double error = DistanceToPolyline({object.x, object.y}, path);
    path_error_max = std::max(path_error_max.value_or(0.0), error);
  }
  if (after_settle > 0) {
    metrics->object_contact_fraction = static_cast<double>(in_contact) / after_settle;
    metrics->object_contact_all_fraction = static_cast<double>(all_in_contact) / after_settle;
  }
  metrics->object_path_error_max_m = path_error_max;
  if (!options.objects.empty() && !log.object_truths.empty()) metrics->collisions_robot_object = robot_object;
}

}  // namespace

bool IsObstacleAvoidanceMode(const std::string& mode) {
  const std::string leaf = Leaf(mode);
  return leaf.size() >= 4 && leaf.compare(0, 2, "SD") == 0 && leaf.compare(leaf.size() - 2, 2, "oC") == 0;
}

bool IsRecoveryMode(const std::string& mode) {
  const std::string leaf = Leaf(mode);
  return leaf == "CollisionRecovery" || leaf == "AutonNavig";
}

ReportOptions ReportOptionsFromConfig(const config::ScenarioConfig& scenario) {
  ReportOptions options;
  options.scenario = scenario.name;
  options.settle = scenario.report.settle;
  options.d = scenario.gains.d;
  for (const auto& robot : scenario.robots) options.footprints[robot.id] = {robot.truck.length, robot.truck.width};
  options.obstacles = scenario.obstacles;
  options.obstacles_known = true;
  options.objects = scenario.objects;
  options.faults = scenario.faults;
  options.safety_enabled = scenario.safety.enabled;
  if (scenario.leader.mode == config::LeaderMode::kPath && !scenario.robots.empty()) {
    const controllers::Pose start = controllers::PoseFromConfig(scenario.robots.front().start);
    options.leader_path = SampleLeaderReference(controllers::LeaderReferenceFromConfig(scenario.leader, start));
    for (const config::ObjectConfig& object : scenario.objects) {
      options.object_paths.push_back(ObjectReferencePath(options.leader_path, start, object));
    }
  }
  return options;
}

RunMetrics ComputeRunMetrics(const RunLog& log, const RunSeries& series, const ReportOptions& options) {
  if (!(options.settle >= 0.0) || !std::isfinite(options.settle)) {
    throw std::invalid_argument("report settle must be >= 0 s, got " + std::to_string(options.settle));
  }
  if (!(options.d > 0.0) || !std::isfinite(options.d)) {
    throw std::invalid_argument("report d must be > 0 m, got " + std::to_string(options.d));
  }
  for (const config::FaultConfig& fault : options.faults) {
    if (!std::isfinite(fault.start) || !std::isfinite(fault.end) || !(fault.end > fault.start)) {
      throw std::invalid_argument("report fault of robot " + std::to_string(fault.robot) +
                                  " must have finite start < end, got [" + std::to_string(fault.start) + ", " +
                                  std::to_string(fault.end) + ") s");
    }
  }
  RunMetrics metrics;
  metrics.scenario = options.scenario;
  metrics.duration_s = series.duration;
  metrics.real_time_factor = series.real_time_factor;
  CountCollisions(log, options, &metrics);
  CountFrames(log, &metrics);
  MeasureObjects(log, series, options, &metrics);
  const std::vector<double> formation_changes = FormationChangeTimes(log, series.start_utime);
  std::map<int, std::vector<double>> unrecovered_faults;  // by follower id
  std::map<int, double> final_grasp;                      // by follower id, with a carried object
  std::map<double, double> leader_speed;  // robot 1's truth |v| by row time
  for (const RobotSeries& robot : series.robots) {
    if (robot.id != 1) continue;
    for (const RobotRow& row : robot.rows) leader_speed[row.t] = std::abs(row.v);
  }
  for (const RobotSeries& robot : series.robots) {
    metrics.robots.push_back(RobotMetricsOf(robot, options, series.duration));
    if (!robot.leaders.empty() && !leader_speed.empty()) {
      MeasureMovingSeparationOf(robot, leader_speed, options.settle, &metrics.robots.back());
    }
    if (!robot.leaders.empty()) {
      MeasureVerdictOf(robot, formation_changes, options.settle, series.duration, &metrics.robots.back());
      std::vector<double> unrecovered =
          MeasureFaultRecoveryOf(robot, options.faults, series.duration, &metrics.robots.back());
      if (!unrecovered.empty()) unrecovered_faults[robot.id] = std::move(unrecovered);
      const std::optional<double> grasp = FinalGraspFractionOf(log, series, options, robot);
      if (grasp) final_grasp[robot.id] = *grasp;
    }
    if (options.safety_enabled && robot.id >= 2) {
      int interventions = 0;
      for (const omniform_msgs::command_t& command : log.commands) {
        if (command.robot == robot.id && command.safety_intervened) ++interventions;
      }
      metrics.robots.back().safety_interventions = interventions;
    }
  }
  JudgeRun(series, unrecovered_faults, final_grasp, &metrics);
  MeasureLyapunov(series, &metrics);
  metrics.formation_changes = FormationChangesOf(log, series.start_utime);
  metrics.triangulation =
      LocalizerMetricsOf(series.localizer, omniform_msgs::team_pose_t::MODE_TRIANGULATION, options.settle);
  metrics.pairwise = LocalizerMetricsOf(series.localizer, omniform_msgs::team_pose_t::MODE_PAIRWISE, options.settle);
  std::vector<int> followers;
  for (const LeaderVelocitySeries& s : series.leader_velocity) {
    if (followers.empty() || followers.back() != s.follower) followers.push_back(s.follower);
  }
  for (const int follower : followers) {
    metrics.leader_velocity.push_back(LeaderVelocityMetricsOf(follower, series.leader_velocity, options));
  }
  return metrics;
}

}  // namespace omniform::report
