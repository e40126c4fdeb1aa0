#pragma once
// A run's log turned into time series per robot (DESIGN.md "Contract of the
// tools", formation_report): the rows of robot_<i>.csv, the mode intervals of
// Fig. 12, the leader-velocity pairs of Fig. 16 and the localizer's samples.
//
// One row per R<i>.POSE_TRUTH sample of robot i (the simulator's truth; a log
// without truth gives no rows). At a row's time t every other stream is held
// at its latest sample at or before t (zero-order hold), and used only when
// that sample is at most kMaxSampleAge old:
//   - v_cmd, ω_cmd from R<i>.CMD, the mode from R<i>.MODE (held for ever);
//   - for each leader j of i: the truth (l_ji, ψ_ji) from both robots' truth
//     by controllers::SeparationBearingFromPoses (l from the leader's centre
//     to the follower's point P_i, d ahead of its centre; ψ in the leader's
//     frame, π = behind);
//     the estimate from R<i>.LEADER_ESTIMATE (ρ, β, θ_j − θ_i in i's body
//     frame, status tracking or predicting) by
//     controllers::SeparationBearingFromFollowerView;
//     the desired (l, ψ) from the TEAM.FORMATION edge j → i then in force
//     (desired_l as published, i.e. with any dilation already applied).
// Leaders of i: every robot that is the `from` of an edge into i in any
// formation, or the `leader` of any of i's estimates.
//
// Units: seconds since the run's start (the earliest utime in the log),
// metres, radians, m/s, rad/s. Pure: no I/O.
#include <optional>
#include <string>
#include <vector>

#include "omniform/controllers/controller_types.h"
#include "omniform/report/run_log.h"

namespace omniform::report {

/// [s] a held sample older than this is not used (10 control periods).
inline constexpr double kMaxSampleAge = 0.5;

/// Leader j of a robot at one row; empty when not available then.
struct LeaderSample {
  std::optional<double> separation;           ///< l_ji [m], truth
  std::optional<double> bearing;              ///< ψ_ji [rad], truth
  std::optional<double> separation_estimate;  ///< [m]
  std::optional<double> bearing_estimate;     ///< [rad]
  std::optional<double> separation_desired;   ///< [m]
  std::optional<double> bearing_desired;      ///< [rad]
  /// The edge's formation_edge_t CONTROLLER_* (with the desired values): whether
  /// the controller of the edge controls ψ (SBC, dilation) or only l (SSC, SDoC).
  std::optional<int8_t> controller;
};

struct RobotRow {
  double t = 0.0;                 ///< [s] since the run's start
  controllers::Pose pose;         ///< truth, world frame
  double v = 0.0;                 ///< [m/s] truth
  double omega = 0.0;             ///< [rad/s] truth
  std::optional<double> v_command;      ///< [m/s]
  std::optional<double> omega_command;  ///< [rad/s]
  std::string mode;               ///< "" before the first R<i>.MODE
  std::vector<LeaderSample> leaders;  ///< one per RobotSeries::leaders, same order
};

/// The robot was in `mode` during [start, end).
struct ModeInterval {
  std::string mode;
  double start = 0.0;  ///< [s]
  double end = 0.0;    ///< [s]
};

struct RobotSeries {
  int id = 0;
  std::vector<int> leaders;         ///< ascending
  std::vector<RobotRow> rows;       ///< ascending t
  std::vector<ModeInterval> modes;  ///< from the first MODE message to the end of the run
  int mode_switches = 0;            ///< changes of mode over the whole run (the first entry is none)
  bool has_modes = false;           ///< any R<i>.MODE message
};

/// Follower's estimate of its leader's (v, ω) against the leader's truth (Fig. 16).
struct LeaderVelocitySample {
  double t = 0.0;  ///< [s]
  double v_true = 0.0, omega_true = 0.0;            ///< leader's truth
  double v_estimate = 0.0, omega_estimate = 0.0;    ///< from the follower's estimate
};

struct LeaderVelocitySeries {
  int follower = 0;
  int leader = 0;
  std::vector<LeaderVelocitySample> samples;
};

/// One TEAM.POSE sample: its mode and the mean relative range error over
/// every pair of valid poses, |d̂_ab − d_ab| / d_ab, against the truth.
struct LocalizerSample {
  double t = 0.0;    ///< [s]
  int mode = 0;      ///< team_pose_t::MODE_*
  double duration = 0.0;  ///< [s] until the next sample (or the run's end)
  std::optional<double> range_error_fraction;
};

struct RunSeries {
  int64_t start_utime = 0;  ///< [µs] the run's t = 0
  double duration = 0.0;    ///< [s] from the first to the last utime in the log
  std::vector<RobotSeries> robots;                ///< ascending id; robots with truth only
  std::vector<LeaderVelocitySeries> leader_velocity;  ///< ascending (follower, leader)
  std::vector<LocalizerSample> localizer;         ///< ascending t
  std::optional<double> real_time_factor;         ///< the last SIM.CLOCK's
};

/// Builds the series; `d` [m] > 0 is the offset of the reference point P
/// (config gains.d). Throws std::invalid_argument for d ≤ 0.
RunSeries BuildRunSeries(const RunLog& log, double d);

/// The robot with this id, or nullptr.
const RobotSeries* FindRobot(const RunSeries& series, int id);

}  // namespace omniform::report
