#pragma once
// The `estimators` section: settings of the leader observer (EKF, §V-A), the
// team localizer (§V-B) and the stale-input age both agents use. Plain
// values; omniform/estimators/estimator_config_adapters.h turns them into the
// cores' parameter structs. Every default equals the core's default
// (LeaderEkfParams, TeamLocalizerParams; checked in
// tests/estimators/estimator_config_test.cc).
// Units: metres, seconds, radians (the YAML spells the unit in each key;
// angles and angular rates there are in degrees). Keys: configs/README.md.

#include "omniform/config/config_node.h"

namespace omniform::config {

/// Process noise, gating and loss handling of each follower's EKF.
struct LeaderObserverConfig {
  double leader_acceleration_sigma = 0.05;          ///< [m/s² per √Hz] σ_a, random walk of v_i
  double leader_angular_acceleration_sigma = 0.05;  ///< [rad/s² per √Hz] σ_α, random walk of ω_i
  double follower_speed_sigma = 0.01;               ///< [m/s] executed − commanded v_j
  double follower_turn_rate_sigma = 0.01;           ///< [rad/s] executed − commanded ω_j
  double gate_chi_square = 13.8155;                 ///< χ²₂ gate on the innovation (99.9 %)
  int max_consecutive_rejections = 5;               ///< gated measurements in a row → re-initialize
  double lost_after = 1.0;                          ///< [s] without a measurement → STATUS_LOST
  /// Fuse each leader's own bearing of the follower (the relative heading,
  /// §V-B pair-wise; estimators/leader_observer.h).
  bool use_leader_detections = true;
  /// Measure each leader's (v_i, ω_i) from its own commands on R<i>.CMD
  /// through its truck's drive model (estimators/leader_observer.h): the
  /// feed-forward then no longer takes a follower held back for a faster leader.
  bool use_leader_commands = false;
  double leader_command_speed_sigma = 0.02;      ///< [m/s] executed − modelled v_i
  double leader_command_turn_rate_sigma = 0.02;  ///< [rad/s] executed − modelled ω_i
  /// With use_leader_commands: the (v_i, ω_i) published for the laws'
  /// feed-forward lead the leader's modelled velocity by the follower's own
  /// truck lag (estimators/leader_observer.h, compensate_truck_lag).
  bool compensate_truck_lag = false;
  /// A gated measurement is tried once more against "the follower's truck
  /// did not do what its model says" (held back, released, pushed), bounded
  /// by that truck's top speed and turn rate (estimators/leader_ekf.h).
  bool follower_fault_hypothesis = true;
};

/// Mode switching and frame assembly of the centralized localizer.
struct TeamLocalizerConfig {
  double min_interior_angle = 0.17453292519943295;  ///< [rad] 10° (§V-B): below it, pair-wise
  double angle_hysteresis = 0.05235987755982988;    ///< [rad] 3°: back to triangulation above 13°
  int visibility_dwell = 3;                         ///< frames a triple must stay visible to be used again
  double wait = 0.025;                              ///< [s] run time to wait for a tick's missing robots
};

/// Where every follower's controller takes its leaders' relative state from
/// (DESIGN.md "Processes and data flow"): its own EKF (§V-A, with the
/// leader's estimated (v, ω) as feed-forward), or the centralized team
/// localizer (§V-B, TEAM.POSE of robot 1's node; relative state only, no
/// leader velocity: pure feedback, the runs of §VI-B.2, Figs. 14–15).
enum class ControllerInput { kLeaderObserver, kTeamLocalizer };

struct EstimatorConfig {
  ControllerInput controller_input = ControllerInput::kLeaderObserver;
  /// [s] a robot's detections older than this are not used (the localizer
  /// treats that robot as seeing nothing; the observer predicts on its own
  /// timer and drops late frames); a command older than this is no longer in
  /// force (the truck has stopped).
  double stale_input_age = 0.25;
  LeaderObserverConfig leader_observer;
  TeamLocalizerConfig team_localizer;
};

/// Reads the `estimators` map (absent: all defaults). Throws ConfigError for
/// an unknown, mistyped or out-of-range key, and when
/// min_interior_angle_deg + angle_hysteresis_deg is not below 60°.
EstimatorConfig ReadEstimatorConfig(const ConfigNode& node);
/// YAML spellings of controller_input: leader_observer, team_localizer.
const EnumNames<ControllerInput>& ControllerInputNames();

}  // namespace omniform::config
