#pragma once
// LeaderObserver: the live object around follower R_j's EKF leader observers
// (§V-A, Fig. 8; the core is LeaderEkf). One object serves one follower and
// every leader it may keep a constraint with (two for SSC / dilation).
//
// @system LeaderObserver
// @input  R<j>.DETECTIONS     (detections_t)       the follower's own detections, one message a frame
// @input  R<j>.CMD            (command_t)          the follower's own commanded (v_j, ω_j)
// @input  R<i>.CMD            (command_t)          each leader's commands, with use_leader_commands
// @output R<j>.LEADER_ESTIMATE (leader_estimate_t) one message per leader per frame (field `leader`)
// @endsystem
//
// Per frame (a detections_t with utime t_k): every leader's filter is
// predicted from the previous frame's t_{k−1} to t_k and updated with the
// detection whose teammate is that leader — of several (the detector keeps
// every candidate of an identity: a misread band, a cut collar), the one
// nearest the filter's state, smallest νᵀS⁻¹ν (LeaderEkf::SquaredMahalanobis:
// gated nearest neighbour; the best `quality` before the filter has a state);
// a frame_rejected frame, or a leader absent from it, predicts only. The
// estimate is published with the frame's tick and utime. dt comes from utime
// differences; the first frame initializes (dt = 0); a huge dt is the core's
// to handle (a loss: the next measurement re-initializes).
//
// Commands: a command_t is in force from its utime until the next one (the
// controller answers frame k with a CMD for the interval [t_k, t_{k+1}]). The
// prediction over [t_{k−1}, t_k] is split at every command that took effect
// inside it, so it is exact whatever the order in which CMD and DETECTIONS of
// one tick arrive. Before the first command, and from stale_input_age after
// the last one, the follower is commanded to stand still (the simulator stops a
// truck whose commands stop, DESIGN.md "Time"). A command with a non-finite
// v or ω is ignored.
//
// The leaders' view of the follower (use_leader_detections; §V-B's
// pair-wise localization): leader i's own detections of frame k say at which
// bearing it sees R_j, and with R_j's bearing of R_i that is the relative
// heading φ (leader_ekf.h, HeadingMeasurement), which the motion alone
// reveals only slowly and not at all while the leader stands still or the
// follower's own motion is not what it commanded (a truck held back). Frame
// k is then fused once R_j's detections of k and every leader's detections
// of k are in — a deterministic set, so lockstep runs replay bit for bit —
// or earlier without a leader's when: R_j's frame k + 1 arrives first (the
// leader's frame k is late: superseded), the leader's process is lost
// (no R<i>.HEARTBEAT for teammate_lost_after on wall_clock, as for the
// controllers), or the stall timer fires.
//
// Executed motion: the EKF's input is what the follower's truck *did*, not
// what it was told (follower_motion_model.h: a car-like truck lags its
// speed command and turns at the commanded curvature times its lagged
// speed; a filter that takes the command as executed is inconsistent in the
// closed loop). With `follower_truck` set (the config's truck limits, always
// in a deployment) each command piece is turned into the truck's arc by a
// FollowerMotionModel; the EKF's follower σ's then cover only what the model
// misses. Without it the command is the input, as in the paper's eq. 29.
//
// The leaders' commands (use_leader_commands): leader i's own command_t on
// R<i>.CMD, which its truck's drive model (leader_trucks, as for the
// follower's) turns into the velocity it executes, is a measurement of the
// filter's v_i, ω_i (LeaderEkf::UpdateLeaderVelocity): at frame k, the
// velocity its commands gave it over [t_{k−1}, t_k], fused *before* that
// interval is predicted (and again after a re-initialization), so that φ,
// which integrates ω_i − ω_j (eq. 29), moves with the leader's turn rate of
// that interval and not the one before (a leader that is itself a follower
// on its curvature limit switches it from one period to the next). Without
// it only the relative motion is observed, and what the follower's model
// misses of its own motion (held back by a load it pushes) goes into v_i,
// ω_i — a feed-forward (eqs. 2–3, 15–16) that winds up; and a leader that is
// a follower, whose (v_i, ω_i) change faster than any random walk a filter
// can assume and stay informative, is estimated tens of percent off (the
// scale scenarios, DESIGN.md "Geometric sensing"). A command is in force as the follower's own are (from its
// utime; stopped from stale_input_age after the last one); the leader's
// command for frame k − 1 precedes frame k in a lockstep run (the simulator
// steps on it), so the input is deterministic.
//
// The follower's truck lag in the feed-forward (compensate_truck_lag, with
// use_leader_commands and both trucks' drive models). The laws feed v_i, ω_i
// forward (eqs. 2–3, 20–21) as the velocity to command the follower's truck,
// but that truck reaches its command only after its lag τ_j
// (controllers/car_like_model.h), and the leader's velocity known at frame k
// is the mean of [t_{k−1}, t_k]. Each link then hands its leader's motion on
// late by about τ_j + ΔT: a follower passes its leaders' motion on through
// (k1 + s L(s)) / (s + k1) with L = e^(−s ΔT) / (1 + τ_j s), whose gain peaks
// at 1.045 (0.76 rad/s; k1 = 0.3, τ_j = 0.15 s, ΔT = 0.05 s), and a chain of
// followers compounds it link after link (DESIGN.md "Long chains of
// followers"); with the lag undone L = e^(−s ΔT), 1.015. With the flag the
// published leader_v, leader_omega are, while the leader's commands are in,
// its velocity from them led by what its drive model says of the lag: the
// interval's mean, plus its speed at t_k less that mean, plus τ_j times its
// acceleration at t_k (v̇ = (c − v)/τ_i, bounded by its a_max); ω the same
// on the commanded curvature. A first-order lag is undone so: a truck
// commanded v + τ_j v̇ moves at v. For identical trucks that is the leader's
// own command, so the follower moves as its leader did one control period
// before. They are not the filter's v_i, ω_i, whose random walk follows a
// step of the commands over several periods (its lag would stay in the
// feed-forward); the filter's state (estimate.state) is untouched.
//
// Stale input (all counted in stats()):
//  - a detections_t not newer than the last one taken (a duplicate or a
//    reordered frame), or older than the filters' time (overtaken by the
//    stall timer), is dropped: fusing it would apply an old measurement to a
//    state that has moved on (one at exactly the filters' time is taken);
//  - a detections_t older than stale_input_age on arrival (run's clock) is
//    dropped in the same way: the leader has moved since;
//  - when no detections_t has been taken for stale_input_age (vision stalled,
//    link lost), a timer of period stall_period predicts every filter to the
//    run's clock and publishes, stamped now and with the last frame's tick:
//    the status goes STATUS_PREDICTING, then STATUS_LOST after lost_after,
//    so no controller acts on a frozen TRACKING estimate.
//  - a message for another robot (its `robot` field) is ignored.
// Malformed messages never reach the handlers: the Bus's guarded decode
// drops them.
//
// Units: metres, seconds, radians; utime in microseconds of the run's clock.
// The published state is LeaderEkf's [ρ, β, θ_i − θ_j, v_i, ω_i] with its
// 5 × 5 covariance (row-major in covariance[r][c]).

#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <vector>

#include "omniform/agents/live_object.h"
#include "omniform/agents/teammate_liveness.h"
#include "omniform/controllers/truck_limits.h"
#include "omniform/estimators/command_history.h"
#include "omniform/estimators/follower_motion_model.h"
#include "omniform/estimators/leader_ekf.h"
#include "omniform/messages/messages.h"

namespace omniform::estimators {

struct LeaderObserverParams {
  int follower = 2;              ///< j, ≥ 1
  std::vector<int> leaders{1};   ///< the i's, distinct, ≥ 1, ≠ follower, at least one
  LeaderEkfParams ekf;
  double stale_input_age = 0.25;  ///< s (config estimators.stale_input_age_s)
  double stall_period = 0.05;     ///< s, period of the stall timer (the control period ΔT)
  /// The follower's own truck: when set, the EKF's input is the motion this
  /// drive model gives for the commands (header comment), else the commands.
  std::optional<controllers::TruckLimits> follower_truck;
  /// Fuse each leader's bearing of the follower from its R<i>.DETECTIONS
  /// (header comment); config estimators.leader_observer.use_leader_detections.
  bool use_leader_detections = false;
  /// Measure each leader's (v_i, ω_i) from its R<i>.CMD (header comment);
  /// config estimators.leader_observer.use_leader_commands.
  bool use_leader_commands = false;
  /// Each leader's truck (the drive model of its commands), parallel to
  /// `leaders`; empty: the command is the velocity.
  std::vector<controllers::TruckLimits> leader_trucks;
  /// [m/s] each leader's grasp pressure on a carried object
  /// (controllers/grasp_pressure.h), parallel to `leaders`; empty: none. A
  /// leader pressing a carried object moves at its pace, its command less
  /// that offset (the object's squeeze makes it up): with
  /// use_leader_commands its command's velocity is taken so
  /// (controllers::GraspPace), the pace the laws feed forward.
  std::vector<double> leader_grasp_offsets;
  /// With use_leader_commands, follower_truck and leader_trucks: publish
  /// v_i, ω_i led by the follower's truck lag (header comment); config
  /// estimators.leader_observer.compensate_truck_lag.
  bool compensate_truck_lag = false;
  double leader_command_speed_sigma = 0.02;      ///< m/s, > 0: executed − modelled v_i
  double leader_command_turn_rate_sigma = 0.02;  ///< rad/s, > 0: executed − modelled ω_i
  /// With use_leader_detections: a leader silent (R<i>.HEARTBEAT) for longer
  /// than teammate_lost_after [s] on this clock is not waited for. Off when null.
  const agents::Clock* wall_clock = nullptr;
  double teammate_lost_after = 0.0;

  /// Throws std::invalid_argument naming the first field out of range
  /// (including ekf's, through LeaderEkfParams::Validate).
  void Validate() const;
};

class LeaderObserver final : public agents::LiveObject {
 public:
  /// What the agent did with its input; read with stats() from any thread.
  struct Stats {
    uint64_t frames = 0;              ///< detections_t taken
    uint64_t frames_rejected = 0;     ///< of those, frame_rejected
    uint64_t stale_frames = 0;        ///< dropped: not newer than the filters, or too old on arrival
    uint64_t foreign_messages = 0;    ///< dropped: `robot` is not the follower
    uint64_t invalid_commands = 0;    ///< dropped: non-finite v or ω (own or a leader's)
    uint64_t leader_velocities = 0;   ///< leaders' velocities from their commands given to a filter
    uint64_t stall_predictions = 0;   ///< published by the stall timer
    uint64_t published = 0;           ///< leader_estimate_t sent
    uint64_t headings = 0;            ///< relative headings from a leader's detections given to a filter
    uint64_t leader_frames_missing = 0;  ///< frames fused without a leader's detections (late or lost)
  };

  /// Subscribes and sets the stall timer; Start() begins. `clock` is the
  /// run's clock (simulated or wall). Throws std::invalid_argument for bad params.
  LeaderObserver(agents::Bus& bus, agents::Clock& clock, LeaderObserverParams params);
  ~LeaderObserver() override;
  void OnStart() override;

  const LeaderObserverParams& params() const { return params_; }
  Stats stats() const;

 private:
  void OnDetections(const omniform_msgs::detections_t& detections);
  void OnLeaderDetections(int leader, const omniform_msgs::detections_t& detections);
  /// Fuses the pending own frames, in order, whose leaders' frames are in
  /// (or that cannot wait: `force`, or a newer own frame is pending).
  void FusePending(bool force);
  bool LeaderLost(int leader) const;
  void OnCommand(const omniform_msgs::command_t& command);
  void OnLeaderCommand(size_t leader_index, const omniform_msgs::command_t& command);
  /// `command` into `history` when it is robot `robot`'s and finite, else counted.
  void FileCommand(int robot, const omniform_msgs::command_t& command, CommandHistory* history);
  /// With use_leader_commands: leader i's velocity over [from, to] from its
  /// commands (the last piece's executed velocity); advances its model and,
  /// with compensate_truck_lag, sets leader_feed_forward_[i].
  std::optional<FollowerCommand> LeaderVelocity(size_t leader_index, int64_t from, int64_t to);
  void OnStallTimer();
  /// Advances every filter from filter_utime_ to `utime`, the last piece with
  /// each leader's measurement from `detections` (nullptr: predict only), and
  /// publishes one message per leader.
  void StepTo(int64_t utime, int64_t tick, const omniform_msgs::detections_t* detections,
              const std::map<int, omniform_msgs::detections_t>* leader_frames = nullptr);
  void PublishEstimate(int leader_index, int64_t utime, int64_t tick);

  LeaderObserverParams params_;
  std::string estimate_channel_;
  std::vector<LeaderEkf> filters_;          // one per params_.leaders entry
  CommandHistory commands_;                 // the front is in force at filter_utime_
  bool has_time_ = false;
  int64_t filter_utime_ = 0;                // time the filters are at, µs
  int64_t last_frame_utime_ = 0;            // utime of the last detections_t taken, µs
  int64_t last_tick_ = 0;
  int64_t stale_age_us_ = 0;
  std::optional<FollowerMotionModel> motion_;  // set with params_.follower_truck
  // use_leader_commands: each leader's commands and drive model, by leaders index.
  std::vector<CommandHistory> leader_commands_;
  std::vector<std::optional<FollowerMotionModel>> leader_motion_;
  // compensate_truck_lag: each leader's published v_i, ω_i (header comment); empty: the filter's.
  std::vector<std::optional<FollowerCommand>> leader_feed_forward_;
  // use_leader_detections: own frames waiting for their leaders' frames, and
  // the leaders' frames by tick, then leader.
  std::map<int64_t, omniform_msgs::detections_t> pending_own_;
  std::map<int64_t, std::map<int, omniform_msgs::detections_t>> leader_frames_;
  int64_t fused_tick_ = -1;                 // the last own tick fused
  agents::TeammateLiveness liveness_;

  mutable std::mutex stats_mutex_;
  Stats stats_;
};

}  // namespace omniform::estimators
