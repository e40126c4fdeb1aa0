#pragma once
// The control agents of a robot (DESIGN.md "Processes and data flow"): thin
// live objects over FollowerControl, the leader's reference g(t) or reactive
// explorer, and FormationCoordinator.
//
// @system FollowerController (robot j ≥ 2)
// @input  R<j>.DETECTIONS      (detections_t)      whether frame k was rejected
// @input  R<j>.LEADER_ESTIMATE (leader_estimate_t) one per observed leader per frame
// @input  R<j>.OBSTACLE        (obstacle_t)         when use_obstacles
// @input  TEAM.FORMATION       (formation_t)        the active shape (by name, from the config)
// @input  R<i>.HEARTBEAT       (heartbeat_t)        of each leader i, when watching teammates
// @output R<j>.CMD             (command_t)          one per frame, stamped with its tick
// @output R<j>.MODE            (mode_t)             on every transition
// @endsystem
// With `safety.enabled` the saturated command passes the barrier filter
// (safety/safety_filter.h) on what this robot perceives of frame k: the
// teammates in its own R<j>.DETECTIONS (bearing, range; a leader with a
// usable estimate moves with its estimated velocity) and its obstacle
// reading when use_obstacles. A rejected frame holds the last frame's
// teammates, moved with the robot's own last command, for up to
// kSafetyHoldFrames. The command says whether the filter changed it
// (command_t.safety_intervened); counted in safety_interventions(). A robot
// the filter holds standing while its law asks to move, for 3/γ
// (safety/safety_hold.h), is told so on its next frame: its hybrid
// controller backs away from the point that holds it (the collision
// recovery), the manoeuvre's commands filtered as any other.
//
// @system LeaderController (robot 1)
// @input  R1.DETECTIONS (detections_t) the frame clock of robot 1 (its tick and utime)
// @input  R1.OBSTACLE   (obstacle_t)   when use_obstacles
// @output R1.CMD, R1.MODE
// @endsystem
//
// @system Coordinator (on robot 1)
// @input  R1.OBSTACLE    (obstacle_t)
// @output TEAM.FORMATION (formation_t) at start, on every change, and once a second
// @endsystem
//
// Ticks: a controller answers frame k once every input of frame k is in
// (its own detections of frame k, all observed leaders' estimates, and the
// obstacle reading when used — unless the frame was rejected as corrupt, for
// which the obstacle detector publishes nothing and the last reading holds),
// so that a lockstep run is deterministic whatever order the inputs arrive in.
// If a later frame completes first, the older one is dropped (counted).
// Formation switches are ticks too: a TEAM.FORMATION decided on frame k
// (its `tick`) is in force for the followers' frames after k, never for k
// itself; and robot 1's LeaderController, when its node runs the
// Coordinator, answers frame k only once the Coordinator has decided on
// frame k's obstacle reading (and published any change). The change is thus
// on the bus before robot 1's command of frame k, hence before the
// simulator can produce frame k + 1: every follower switches at the same
// frame in every run, whatever the threads' timing. (Formations are taken
// in the order they arrive, by their tick, not by seq: one coordinator's
// messages come in order; a reordering network could bring an older one
// back until the next once-a-second repeat.)
// An estimate that is neither TRACKING nor PREDICTING (uninitialized, or
// LOST: the estimator's lost_after without a measurement) is not used: the
// mode logic sees that leader as lost. A prediction is used: a few frames
// rejected or gated in a row are the loop's normal lot (15-20 % corrupted
// frames), and falling to autonomous navigation for each such gap costs
// more than the prediction's drift, which the EKF bounds.
// With the team localizer as input (estimators.controller_input:
// team_localizer) the estimates of frame k come from robot 1's node
// (estimators/team_leader_estimates.h), from TEAM.POSE of frame k, and
// carry no leader velocity (pure feedback); if robot 1's node is lost (no
// heartbeat) the frame is answered without them (ControllerAgentParams::
// estimate_source).
// So is a leader whose process is lost (no heartbeat, see
// ControllerAgentParams): its truck may still be in view, standing where its
// last command left it, but it no longer keeps the formation.

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "omniform/agents/live_object.h"
#include "omniform/agents/teammate_liveness.h"
#include "omniform/config/scenario_config.h"
#include "omniform/controllers/leader_reference.h"
#include "omniform/controllers/truck_limits.h"
#include "omniform/formation/follower_control.h"
#include "omniform/formation/formation_coordinator.h"
#include "omniform/messages/messages.h"
#include "omniform/safety/safety_filter.h"
#include "omniform/safety/safety_hold.h"

namespace omniform::formation {

struct ControllerAgentParams {
  bool use_obstacles = false;      ///< wait for, and use, R<i>.OBSTACLE of each frame
  /// Followers: watch each leader's R<i>.HEARTBEAT on `wall_clock`; a leader
  /// silent for longer than `teammate_lost_after` [s] (or never heard for
  /// that long since the start) is dropped as a leader — the mode logic
  /// then picks another leader by the control graph, or stops — until it is
  /// heard again. Off when wall_clock is null or teammate_lost_after ≤ 0.
  const agents::Clock* wall_clock = nullptr;
  double teammate_lost_after = 0.0;
  /// Followers: the robot whose node publishes this follower's leader
  /// estimates, 0 for its own node (its LeaderObserver). With the team
  /// localizer as input (estimators.controller_input) it is robot 1; when
  /// watching teammates and that robot's heartbeat is lost, a frame is
  /// answered without waiting for the estimates that will not come: the
  /// leaders whose estimate is missing are lost for the mode logic.
  int estimate_source = 0;
};

/// The safety filter of `robot` as the scenario configures it (its safety
/// section, P's offset gains.d, the robot's truck limits).
safety::SafetyFilterParams SafetyFilterParamsOf(const config::ScenarioConfig& scenario, int robot);

class FollowerController final : public agents::LiveObject {
 public:
  /// `leaders`: the robots this follower's LeaderObserver estimates.
  FollowerController(agents::Bus& bus, agents::Clock& clock, const config::ScenarioConfig& scenario, int robot,
                     std::set<int> leaders, ControllerAgentParams params = {});
  ~FollowerController() override;

  uint64_t commands() const { return commands_.load(); }
  uint64_t dropped_frames() const { return dropped_frames_.load(); }
  /// Times a leader was found lost (each loss counts once).
  uint64_t leaders_lost() const { return leaders_lost_.load(); }
  /// Commands the safety filter changed (0 without safety.enabled).
  uint64_t safety_interventions() const { return safety_interventions_.load(); }

  /// Frames a rejected frame's perception is bridged by the last one (0.5 s at 20 Hz).
  static constexpr int kSafetyHoldFrames = 10;

 private:
  struct Frame {
    int64_t utime = 0;
    std::optional<bool> rejected;  // from the frame's detections
    std::map<int, omniform_msgs::leader_estimate_t> estimates;
    std::optional<omniform_msgs::obstacle_t> obstacle;
    std::vector<omniform_msgs::detection_t> detections;  // kept with safety.enabled only
  };
  /// What the safety filter sees of `frame` (the header's block); updates the held perception.
  std::vector<safety::PerceivedPoint> PerceivedPoints(const Frame& frame);
  void OnDetections(const omniform_msgs::detections_t& detections);
  void OnEstimate(const omniform_msgs::leader_estimate_t& estimate);
  void OnObstacle(const omniform_msgs::obstacle_t& obstacle);
  void OnFormation(const omniform_msgs::formation_t& formation);
  void ApplyFormationFor(int64_t tick);
  void TryFrame(int64_t tick);
  void OnStart() override;
  bool Watching() const { return params_.wall_clock != nullptr && params_.teammate_lost_after > 0; }
  /// The leaders lost now; says so on stderr when the set changes.
  std::set<int> LostLeaders();
  /// The node publishing the estimates (params_.estimate_source, not this
  /// robot's own) is lost: its heartbeat stopped.
  bool EstimateSourceLost() const;

  config::ScenarioConfig scenario_;
  int robot_;
  std::set<int> leaders_;
  agents::TeammateLiveness liveness_;
  std::set<int> lost_;
  ControllerAgentParams params_;
  FollowerControl control_;
  std::string formation_name_;
  std::map<int64_t, std::string> formations_;  // received, by the tick they were decided on, not yet in force
  std::string mode_;  // the last one published
  std::map<int64_t, Frame> pending_;
  std::optional<omniform_msgs::obstacle_t> last_obstacle_;
  int64_t last_tick_ = -1;
  int64_t seq_ = 0;
  std::atomic<uint64_t> commands_{0};
  std::atomic<uint64_t> dropped_frames_{0};
  std::atomic<uint64_t> leaders_lost_{0};
  std::optional<safety::SafetyFilter> safety_;  // safety.enabled
  std::optional<safety::SafetyHold> safety_hold_;  // with safety_
  double safety_hold_bearing_ = std::numeric_limits<double>::quiet_NaN();  // named on the last frame
  std::vector<safety::PerceivedPoint> held_teammates_;  // the last good frame's, moved since
  int held_frames_ = 0;                         // rejected frames since they were seen
  controllers::VelocityCommand last_command_;   // as published
  std::atomic<uint64_t> safety_interventions_{0};
};

class LeaderController final : public agents::LiveObject {
 public:
  LeaderController(agents::Bus& bus, agents::Clock& clock, const config::ScenarioConfig& scenario,
                   ControllerAgentParams params = {});
  ~LeaderController() override;

  uint64_t commands() const { return commands_.load(); }

  /// Answer a frame with an obstacle reading only after CoordinatorDecided
  /// for its tick (see the top). Call before Start().
  void AwaitCoordinator() { await_coordinator_ = true; }
  /// The Coordinator has decided on frame `tick`. Thread-safe.
  void CoordinatorDecided(int64_t tick);

 private:
  void OnDetections(const omniform_msgs::detections_t& detections);
  void OnObstacle(const omniform_msgs::obstacle_t& obstacle);
  void TryFrame(int64_t tick);
  bool await_coordinator_ = false;
  int64_t coordinator_tick_ = -1;  // the latest frame the Coordinator decided on

  config::ScenarioConfig scenario_;
  ControllerAgentParams params_;
  std::optional<controllers::LeaderReference> reference_;
  controllers::TruckLimits limits_;
  double grasp_offset_ = 0.0;  // [m/s] its grasp pressure on g(t) (controllers/grasp_pressure.h)
  struct Frame {
    int64_t utime = 0;
    bool rejected = false;
  };
  std::map<int64_t, Frame> frames_;  // detections in
  std::map<int64_t, omniform_msgs::obstacle_t> obstacles_;
  std::optional<omniform_msgs::obstacle_t> last_obstacle_;
  int64_t last_tick_ = -1;
  int64_t seq_ = 0;
  double previous_v_ = 0.0;
  std::string mode_;
  std::atomic<uint64_t> commands_{0};
};

class Coordinator final : public agents::LiveObject {
 public:
  Coordinator(agents::Bus& bus, agents::Clock& clock, const config::ScenarioConfig& scenario);
  ~Coordinator() override;

  int seq() const { return seq_.load(); }

  /// Called on the Coordinator's thread once it has decided on a frame's
  /// obstacle reading (after publishing a change). Set before Start().
  void OnDecided(std::function<void(int64_t tick)> callback) { on_decided_ = std::move(callback); }

 private:
  void OnStart() override;
  std::function<void(int64_t)> on_decided_;
  void OnObstacle(const omniform_msgs::obstacle_t& obstacle);
  void PublishFormation(int64_t tick);

  config::ScenarioConfig scenario_;
  FormationCoordinator coordinator_;
  std::atomic<int> seq_{0};
  int64_t last_tick_ = 0;
  bool announced_ = false;  // the formation published on the run's first frame
  // The formation is repeated once a second for nodes that start late: on
  // the frame a second after the last publication, so that a lockstep run
  // repeats it on the same tick whichever thread serves the coordinator
  // (a timer at the second raced R1's obstacle reading of that tick); the
  // timer repeats it only while no frame has come for a second.
  int64_t ticks_per_repeat_ = 20;
  int64_t next_repeat_tick_ = 0;
  int64_t last_obstacle_utime_ = 0;  // [µs] the run's clock when the last frame came
};

/// The formation_t of a config's formation (shape vectors and edges with
/// their desired values), as the Coordinator publishes it.
omniform_msgs::formation_t FormationMessage(const config::ScenarioConfig& scenario, const std::string& name, int seq,
                                            int64_t tick, int64_t utime);

}  // namespace omniform::formation
