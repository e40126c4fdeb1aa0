#pragma once
// RobotNode: the agents of one robot (DESIGN.md "Processes and data flow"),
// composed the same way in every deployment — formation_node (one process
// per robot, over udpm://), formation_sim --inproc (all robots and the
// simulator in one process, over memq://) and, later, the bridge.
//
//   ColorBlobExtractor    R<i>.IMAGE -> R<i>.DETECTIONS; decodes, checks and
//                         segments each frame once and hands it to
//   EdgeObstacleDetector  (that frame, in-process) -> R<i>.OBSTACLE
//   LeaderObserver        R<i>.DETECTIONS + R<i>.CMD -> R<i>.LEADER_ESTIMATE   (followers)
//   FollowerController    estimates + OBSTACLE + TEAM.FORMATION -> R<i>.CMD, R<i>.MODE (followers)
//   LeaderController      R1.DETECTIONS + R1.OBSTACLE -> R1.CMD, R1.MODE        (robot 1)
//   Coordinator           R1.OBSTACLE -> TEAM.FORMATION                        (robot 1)
//   TeamLocalizerAgent    all DETECTIONS -> TEAM.POSE                          (robot 1, optional)
//   TeamLeaderEstimates   TEAM.POSE -> R<j>.LEADER_ESTIMATE of every follower j (robot 1, with
//                         estimators.controller_input: team_localizer, which also forces the
//                         localizer on; the followers then run no LeaderObserver)
//   HeartbeatAgent        -> R<i>.HEARTBEAT (run.heartbeat_period_s); followers drop a
//                         leader whose heartbeat stops (run.teammate_lost_after_s)
//
// Start() starts the consumers before the producers, so that nothing a
// producer publishes at once is missed; Stop() stops the producers first.

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "omniform/agents/bus.h"
#include "omniform/agents/clock.h"
#include "omniform/agents/executor.h"
#include "omniform/agents/live_object.h"
#include "omniform/config/scenario_config.h"

namespace omniform::nodes {

struct RobotNodeOptions {
  bool use_obstacles = true;   ///< run the obstacle detector and let the controllers use it
  bool team_localizer = true;  ///< on robot 1: the centralized localizer of §V-B
  /// Followers drop a leader whose heartbeat stops (run.teammate_lost_after_s
  /// of wall time). Off for replays, which feed no heartbeats.
  bool watch_teammates = true;
  /// run.threads: pool — the agents' turns run on this executor's workers
  /// (agents/executor.h), which must outlive the node; nullptr (per_agent):
  /// every agent on a thread of its own.
  agents::Executor* executor = nullptr;
};

class RobotNode {
 public:
  /// `run_clock`: simulated (driven by SIM.CLOCK) or wall; `wall_clock`
  /// times the heartbeat. Throws std::invalid_argument for a robot that is
  /// not in the scenario (and what the agents throw for bad settings).
  RobotNode(agents::Bus& bus, agents::Clock& run_clock, agents::Clock& wall_clock,
            const config::ScenarioConfig& scenario, int robot, RobotNodeOptions options = {});
  ~RobotNode();

  void Start();
  void Stop();
  /// Lets every agent handle what is queued to it (agents::LiveObject::Drain),
  /// producers first, as Stop() stops them; false when one did not by `deadline`.
  bool Drain(std::chrono::steady_clock::time_point deadline);

  int robot() const { return robot_; }
  /// The agents' names, in start order.
  std::vector<std::string> AgentNames() const;
  /// Exceptions that escaped any of the agents' handlers so far.
  uint64_t HandlerErrors() const;

 private:
  int robot_;
  // Ordered as started: consumers (controllers) first, producers (perception) last.
  std::vector<std::unique_ptr<agents::LiveObject>> agents_;
};

}  // namespace omniform::nodes
