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
//   separation_error_moving_signed_mean_pct
//                                       100 · (l − l_des) / l_des, signed, over the rows whose robot 1 truth
//                                       speed is ≥ kMovingSpeed: > 0 when the follower trails farther than
//                                       desired while the leader moves (§VI-B.2, Fig. 15: "the actual
//                                       separation distance is always greater than that desired during
//                                       motion", the pure feedback's offset). Followers only, with robot 1's truth
//   separation_tracking_error_nominal_mean_pct, bearing_tracking_error_nominal_mean_deg
//                                       the same two means over the nominal rows only: t ≥ settle and t
//                                       outside [start, end + kFaultRecoveryGrace) of every fault of the
//                                       config (ReportOptions::faults; any type, any robot), i.e. the
//                                       tracking the paper reports apart from the restraint of Fig. 17 and
//                                       the seconds the closed loop needs to converge after it. Present
//                                       whenever a nominal row has the sample (equal to the ordinary mean
//                                       for a run without faults); omitted when no row is nominal
//   time_in_mode_s                      time in each mode within [settle, end]  (Fig. 12)
//   mode_switches                       changes of mode over the whole run
//   localizer time_s                    time in triangulation / pair-wise mode within [settle, end];
//   localizer range_error_mean_pct      100 · mean |d̂_ab − d_ab| / d_ab over pairs and samples
//   leader_velocity v_error_mean_pct    100 · mean|v̂ − v| / mean|v| over the follower's
//                                       estimates of all its leaders (Fig. 16); ω likewise. A ratio of
//                                       means, because v and ω cross zero; omitted when mean|v| or
//                                       mean|ω| is below 1e-3 (a straight line has no ω to be wrong about)
//   leader_velocity v_error_nominal_mean_pct, omega_error_nominal_mean_pct
//                                       the same ratios of means over the nominal samples only (above)
//   collisions                          onsets of contact over the whole run (collision_counter.h);
//                                       robot_obstacle only when the obstacles are known (a config)
//   frames rendered                     with the simulator's truth: POSE_TRUTH ticks whose frame_corruption is
//                                       not FRAME_NONE (a frame was published); without truth: R<i>.IMAGE
//                                       messages. Whole run. Omitted when the run has no frames at all
//   frames corrupted                    POSE_TRUTH ticks with frame_corruption ≥ FRAME_TEARING (tearing,
//                                       snow, colour bleeding, lost sync, dropped): truth only
//   frames rejected                     R<i>.DETECTIONS with frame_rejected, whole run
//   frames rejected_of_corrupted_pct    100 · (corrupted frames whose DETECTIONS say rejected) / (corrupted
//                                       frames with a DETECTIONS), matched on (robot, tick): how much of the
//                                       link corruption the vision caught (§VI: 15–20 % of frames corrupt)
//   frames clean_rejected_pct           the same over the clean frames: what the vision threw away for nothing
//   object contact_fraction             fraction of SIM.OBJECT_TRUTH samples with t ≥ settle that have
//                                       in_contact (a truck touches the object), over every object
//   object contact_all_fraction         the same fraction of samples whose contact_robots hold every robot of
//                                       the run (every truck touches the object: the grasp of §VI-B.4)
//   collisions robot_object             onsets of contact (SIM.OBJECT_TRUTH contact_robots) between a truck
//                                       and a movable object the config does not declare `carried`, whole
//                                       run; touching a carried object is not a collision. Present when the
//                                       config lists objects and the run has their truth
//   object path_error_max_m             max over the whole run and every object of the distance of its
//                                       centre from the path it should follow: g(t) carrying the object's
//                                       initial offset from robot 1 (object_path.h). Needs the config
//                                       (objects and a leader of mode path); omitted otherwise
//   formation_changes                   every TEAM.FORMATION change (a seq or shape that differs from the one
//                                       before it, in time order): t_s and the formation it switched to (Figs. 18–20)
// The stability monitor (lyapunov_monitor.h: V of eq. 8 for a follower with one edge in force, V3 of eq. 23
// with two, from the truth at every row; its definitions of a rise and of an obstacle encounter), per follower
// with R<i>.MODE:
//   lyapunov_switches_judged            mode switches at which V could be compared (same function before and
//                                       after, V at both ends, the window within the run)
//   lyapunov_switches_at_formation_change  switches not judged because the function changed (a formation change)
//   lyapunov_rises_at_switches          judged switches at which V rose (max V over the kLyapunovRiseWindow after
//                                       the switch > V at the row before it + max(kLyapunovRiseFloor,
//                                       kLyapunovRiseRelative · V before))
//   lyapunov_rises_in_obstacles, lyapunov_rises_outside_obstacles
//                                       the same split by obstacle encounter (inside: an obstacle-avoidance mode
//                                       on either side or within kObstacleEncounterMargin of an encounter); the
//                                       paper's target (§IV-B) is 0 outside
//   lyapunov_largest_rise_outside_obstacles  max of V after − V before over the judged switches outside encounters
//   obstacle_encounters                 maximal stretches of obstacle-avoidance modes with gaps < kObstacleEncounterGap
//   obstacle_encounter_switches_max     most mode switches within one encounter, entry and exit included (no
//                                       chattering: at most 2); omitted without an encounter
//
// The verdict of a run (the closed loop's robustness, paper Remark 6), per
// follower (a robot with a leader in RobotSeries::leaders):
//   formation_held_fraction             of the time t ≥ settle that is measured and not planned (below), the
//                                       fraction in which, for every leader of the formation then in force
//                                       (a TEAM.FORMATION edge into the robot), |l − l_des| ≤ 10 % of l_des
//                                       and, on an edge whose controller holds ψ (SBC, eqs. 2–3; dilation,
//                                       eqs. 15–16 — not SSC, eqs. 20–21, whose ψ turns with the leader
//                                       while its separations fix the shape), |wrap(ψ − ψ_des)| ≤ 10°
//                                       (kHeldSeparationFraction, kHeldBearing). Each row weighs the time to the next row (at most
//                                       kMaxSampleAge), as time_in_mode_s does. A row is measured when it has
//                                       a leader in force and the truth of every such leader. Omitted when no
//                                       time is measured and not planned
//   planned_excursion_s                 the time t ≥ settle the switching strategy left the formation on
//                                       purpose, excluded from formation_held_fraction: the robot's mode is
//                                       a separation–distance-to-obstacle one (eqs. 12–13; a mode whose last
//                                       path component starts "SD" and ends "oC": "SDoC", "SD23oC"), or
//                                       it is within kFormationChangeGrace after a formation change (a
//                                       TEAM.FORMATION whose seq or shape differs from the one before it)
//   final_separation_error_pct          100 · |l − l_des| / l_des averaged over the rows of the last
//                                       kFinalWindow of the run (the whole run when shorter) and the leaders
//                                       in force
//   longest_recovery_s                  the longest continuous stretch of the whole run in CollisionRecovery
//                                       or AutonNavig (consecutive intervals of either are one stretch), 0
//                                       when none, not counting the acquisition; only for a follower with
//                                       R<i>.MODE
//   acquisition_s                       the AutonNavig the follower starts in (no leader estimated yet: the
//                                       first frames, or a first frame rejected) up to its first formation
//                                       mode; omitted when it never reaches one (then that stretch is its
//                                       longest_recovery_s) or starts in CollisionRecovery (then the stretch
//                                       from the start is recovery)
//   reversing_s                         the time its truck drove backwards (truth v < −kReversingSpeed)
//   fault_recovery_s                    for each restrain fault of the config on the follower or on one of its
//                                       leaders that ended within the run (end ≤ duration), the time from the
//                                       fault's end to the first row t_r ≥ end from which every row of
//                                       [t_r, t_r + kRecoveryHold] has, for every leader in force,
//                                       |l − l_des| ≤ 10 % of l_des (kHeldSeparationFraction; the run must
//                                       reach t_r + kRecoveryHold, the rows must be measured and no more than
//                                       kMaxSampleAge apart): the follower is back in its formation
//                                       (Fig. 17: "the controller recovers within a few seconds of removing
//                                       the restraint"). Of a fault it never comes back from, the time from
//                                       its end to the end of the run. The maximum over the faults; measured
//                                       to the row (the control tick). Omitted without such a fault
//   fault_recovered                     true when the follower came back from every such fault, else false; with
//                                       fault_recovery_s only
//   safety_interventions                the follower's commands (R<i>.CMD) the safety filter changed
//                                       (command_t.safety_intervened); only with safety.enabled
// and per run:
//   success                             true when no collision (robot_robot, robot_obstacle and robot_object 0
//                                       where known),
//                                       every follower's final_separation_error_pct ≤
//                                       kSuccessMaxFinalSeparationErrorPct (a follower without one fails) or,
//                                       for a follower that carries an object, the grasp held (below), and
//                                       no follower's longest_recovery_s > kSuccessMaxRecovery and no
//                                       follower failed to come back from a restraint that ended at least
//                                       kFaultRecoveryGrace + kRecoveryHold before the end of the run (a run
//                                       that ends sooner is not judged on it); else false.
//                                       Omitted for a run without truth.
//                                       A carried object: what "final separation error" means for a follower
//                                       whose desired place is inside a contact. A follower carries an object
//                                       when the config declares a movable object `carried` and
//                                       SIM.OBJECT_TRUTH has samples of it in the last kFinalWindow; its grasp
//                                       is the fraction of those samples whose contact_robots hold the
//                                       follower and every one of its leaders (RobotSeries::leaders), for
//                                       the carried object it holds best. The object then lies between them
//                                       and sets l: a desired place inside it cannot be reached, and must be
//                                       inside it, because a follower pushes with its drive's force
//                                       m/τ · k1 · (l − l_des) (the P-law of eqs. 2–3 and 15–16 through the
//                                       truck's velocity lag τ), which must carry its share of the object's
//                                       floor friction (configs/paper_box.yaml: 0.75 N a follower, 3.75 cm of
//                                       l − l_des, 4.5 % of l_des, before any force is left to hold the box
//                                       against the leader). There |l − l_des| measures the grasp's squeeze,
//                                       not the follower's convergence: such a follower meets the final
//                                       criterion with final_separation_error_pct ≤
//                                       kSuccessMaxFinalSeparationErrorPct or with its grasp ≥
//                                       kSuccessMinFinalGraspFraction ("failed: R2 final_separation_error_pct
//                                       7.2 > 5 and the carried object held 0.80 of the last 5 s < 0.95").
//                                       final_separation_error_pct itself is unchanged (|l − l_des| / l_des)
//   verdict                             "success", or "failed: " and every failed criterion, "; "-separated
//                                       (e.g. "failed: R2 final_separation_error_pct 7.2 > 5"; "R2 not back
//                                       in formation after the restraint that ended at 70.00 s")
// Units in the names: s, m, pct (per cent), deg; a fraction is in [0, 1].
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "omniform/config/scenario_config.h"
#include "omniform/controllers/controller_types.h"
#include "omniform/report/collision_counter.h"
#include "omniform/report/run_log.h"
#include "omniform/report/run_series.h"

namespace omniform::report {

/// The verdict's thresholds (above).
inline constexpr double kHeldSeparationFraction = 0.10;        ///< |l − l_des| / l_des
inline constexpr double kHeldBearing = 10.0 * 3.14159265358979323846 / 180.0;  ///< [rad]
/// [s] after a formation change: at the controllers' gains k = 1/s the error
/// of the closed loop ż = k (z_d − z) (eqs. 4–5) falls to e⁻³ ≈ 5 % in 3 s.
inline constexpr double kFormationChangeGrace = 3.0;
/// [s] after the end of an injected fault (config `faults`): excluded from the
/// nominal means, by the same e⁻³ argument as kFormationChangeGrace.
inline constexpr double kFaultRecoveryGrace = 3.0;
/// [s] how long the follower must stay within kHeldSeparationFraction of every
/// desired separation to count as back in formation after a restraint.
inline constexpr double kRecoveryHold = 1.0;
inline constexpr double kFinalWindow = 5.0;                     ///< [s]
/// The verdict names at most this many failures, then "and K more": a team
/// of hundreds can fail in hundreds of ways, and cv::FileStorage does not
/// read a string of more than 4 KB back (the sweep reads every run's JSON).
inline constexpr size_t kVerdictFailures = 12;
/// "success", or "failed: " and the failures (at most kVerdictFailures).
std::string ComposeVerdict(const std::vector<std::string>& failures);
/// [m/s] robot 1 "moves" for separation_error_moving_signed_mean_pct.
inline constexpr double kMovingSpeed = 0.05;
inline constexpr double kSuccessMaxFinalSeparationErrorPct = 5.0;
/// Of the last kFinalWindow, the fraction in which a follower that carries an
/// object must touch it together with its leaders (the verdict, above): the
/// contact target of the paper's manipulation (§VI-B.4, docs/RESULTS.md: 95 %).
inline constexpr double kSuccessMinFinalGraspFraction = 0.95;
inline constexpr double kSuccessMaxRecovery = 3.0;              ///< [s]
/// [m/s] a truck slower than −kReversingSpeed (truth) is reversing: above
/// the speed noise of the simulator's contacts.
inline constexpr double kReversingSpeed = 0.05;

/// Whether `mode` is one the switching strategy chooses to leave the formation
/// for an obstacle (SDoC, eqs. 12–13): its last '/'-separated component starts
/// with "SD" and ends with "oC".
bool IsObstacleAvoidanceMode(const std::string& mode);
/// Whether `mode` is CollisionRecovery or AutonNavig (last component).
bool IsRecoveryMode(const std::string& mode);

/// What the report needs beyond the log; defaults when there is no config.
struct ReportOptions {
  std::string scenario;          ///< the metrics' "scenario"
  double settle = 5.0;           ///< [s] report.settle_s, ≥ 0
  double d = 0.1;                ///< [m] gains.d, > 0
  std::map<int, Footprint> footprints;  ///< by robot id; default Footprint otherwise
  std::vector<config::ObstacleConfig> obstacles;
  bool obstacles_known = false;  ///< the obstacles come from the run's config
  std::vector<config::ObjectConfig> objects;  ///< by SIM.OBJECT_TRUTH `object` index
  /// g(t) sampled (object_path.h); empty without a config or with a leader of mode explorer.
  std::vector<controllers::Pose> leader_path;
  /// By object index: the path it should follow (object_path.h); empty without a reference.
  std::vector<std::vector<controllers::BodyPoint>> object_paths;
  /// The config's injected faults, times in seconds of the run (t of
  /// run_series.h); none without a config.
  std::vector<config::FaultConfig> faults;
  bool safety_enabled = false;  ///< the config's safety.enabled: count safety_interventions
};

/// scenario, report.settle_s, gains.d, each truck's footprint, the obstacles,
/// objects and faults of the run's config, and g(t) with each object's path
/// when the leader follows a path. Throws std::invalid_argument for a bad leader
/// segment (a validated config has none).
ReportOptions ReportOptionsFromConfig(const config::ScenarioConfig& scenario);

struct RobotMetrics {
  int id = 0;
  std::optional<double> separation_tracking_error_mean_pct;
  std::optional<double> separation_estimate_error_mean_pct;
  std::optional<double> bearing_tracking_error_mean_deg;
  std::optional<double> separation_error_moving_signed_mean_pct;
  std::optional<double> separation_tracking_error_nominal_mean_pct;
  std::optional<double> bearing_tracking_error_nominal_mean_deg;
  std::optional<int> mode_switches;              ///< only for a robot with R<i>.MODE
  std::map<std::string, double> time_in_mode_s;  ///< empty without R<i>.MODE
  // The verdict's, for a follower only (above).
  std::optional<double> formation_held_fraction;
  std::optional<double> planned_excursion_s;
  std::optional<double> final_separation_error_pct;
  std::optional<double> longest_recovery_s;
  std::optional<double> acquisition_s;
  std::optional<double> reversing_s;
  std::optional<double> fault_recovery_s;
  std::optional<bool> fault_recovered;  ///< with fault_recovery_s
  std::optional<int> safety_interventions;  ///< followers, with safety.enabled only
  // The stability monitor's (above), for a follower with R<i>.MODE only.
  std::optional<int> lyapunov_switches_judged;
  std::optional<int> lyapunov_switches_at_formation_change;
  std::optional<int> lyapunov_rises_at_switches;
  std::optional<int> lyapunov_rises_in_obstacles;
  std::optional<int> lyapunov_rises_outside_obstacles;
  std::optional<double> lyapunov_largest_rise_outside_obstacles;
  std::optional<int> obstacle_encounters;
  std::optional<int> obstacle_encounter_switches_max;
};

/// A change of formation (TEAM.FORMATION).
struct FormationChange {
  double t = 0.0;         ///< [s] since the run's start
  std::string formation;  ///< the shape switched to
};

struct LocalizerModeMetrics {
  double time_s = 0.0;
  std::optional<double> range_error_mean_pct;
};

struct LeaderVelocityMetrics {
  int follower = 0;
  std::optional<double> v_error_mean_pct;
  std::optional<double> omega_error_mean_pct;
  std::optional<double> v_error_nominal_mean_pct;
  std::optional<double> omega_error_nominal_mean_pct;
};

struct RunMetrics {
  std::string scenario;
  double duration_s = 0.0;
  std::optional<double> real_time_factor;
  std::optional<int> collisions_robot_robot;
  std::optional<int> collisions_robot_obstacle;
  std::optional<int> collisions_robot_object;  ///< objects not carried (above)
  std::optional<int> frames_rendered;
  std::optional<int> frames_corrupted;
  std::optional<int> frames_rejected;
  std::optional<double> frames_rejected_of_corrupted_pct;
  std::optional<double> frames_clean_rejected_pct;
  std::optional<double> object_contact_fraction;
  std::optional<double> object_contact_all_fraction;
  std::optional<double> object_path_error_max_m;
  std::vector<RobotMetrics> robots;
  std::vector<FormationChange> formation_changes;  ///< in time order; empty without a change
  std::optional<LocalizerModeMetrics> triangulation;
  std::optional<LocalizerModeMetrics> pairwise;
  std::vector<LeaderVelocityMetrics> leader_velocity;
  std::optional<bool> success;  ///< the verdict (above); empty without truth
  std::string verdict;          ///< "success" or "failed: …"; empty with `success`
};

/// Throws std::invalid_argument for settle < 0, d ≤ 0 or a fault without
/// finite start < end (a validated config has none).
RunMetrics ComputeRunMetrics(const RunLog& log, const RunSeries& series, const ReportOptions& options);

/// Writes `metrics` as the contract's JSON with JsonWriter (json_writer.h).
/// Empty optionals (and empty groups) are omitted, and so is an optional
/// number that is not finite (it does not apply), so that the file never
/// holds a null. `success` and `fault_recovered` are JSON booleans
/// (kMetricsBooleanKeys). The keys of time_in_mode_s keep [A-Za-z0-9_ -]
/// only, as they always had: any other character of a mode name is written
/// as '_' ("formation/SBC" -> "formation_SBC"). Returns false when the file
/// cannot be written.
bool WriteMetricsJson(const RunMetrics& metrics, const std::string& path);

/// The keys of the metrics JSON whose values are booleans, wherever they sit
/// (the run's "success", a robot's "fault_recovered"): a reader that sees
/// them as 1 / 0 (cv::FileStorage) can tell them from counts.
inline constexpr const char* kMetricsBooleanKeys[] = {"success", "fault_recovered"};

}  // namespace omniform::report
