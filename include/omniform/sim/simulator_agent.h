#pragma once
// SimulatorAgent: the live object that owns the SimWorld (DESIGN.md "Time",
// "Processes and data flow" of docs/DESIGN.md).
//
// @system SimulatorAgent
// @input  R<i>.CMD         (command_t) for every robot i
// @output SIM.CLOCK        (sim_clock_t)   once per tick, before the tick's other messages
//         R<i>.POSE_TRUTH  (pose_truth_t)  every robot, every tick
//         R<i>.IMAGE       (frame_t)       every robot, every tick, when a FrameRenderer is given
//         R<i>.DETECTIONS  (detections_t)  sensing.mode geometric: every robot, every tick
//         R<i>.OBSTACLE    (obstacle_t)    sensing.mode geometric: every robot, every tick not lost
// @endsystem
//
// Time modes (config run.time_mode):
//  - lockstep: publishes tick k, then steps as soon as every robot it waits
//    for has answered with a CMD stamped k, or when lockstep_deadline (wall
//    seconds) passes. A robot that missed tick k is counted; its truck keeps
//    its last command for that one step, and stops if it misses the next
//    one too. Deterministic for a given seed when no deadline passes.
//  - realtime: steps with the commands in at absolute deadlines of the
//    monotonic clock, start + k·control_period (RealtimePacer: the time a
//    step takes does not add up; a step a whole period late is an overrun,
//    counted in SimulatorStats).
//  - fast: steps as fast as it can without waiting (open-loop tests).
// Faults (config faults): restrain holds a truck in place; kill_link ignores
// a robot's commands and withholds its frames; drop drops each of its
// commands and frames with a probability (seeded); delay applies its
// commands that many seconds later. A robot whose link is killed or delayed
// is not waited for in lockstep.
// The run ends when simulated time reaches duration: a last SIM.CLOCK with
// running = false, then `on_finished` (on the agent's thread).
// Frames: the robots' frames of a tick are rendered in parallel by a small
// fixed pool (SimulatorOptions::render_threads, the agent's thread among
// them), so the FrameRenderer is called concurrently for different robots,
// never twice at once for one robot (OmniRenderer::Render allows exactly
// that). Which thread renders which robot does not change a byte: a frame
// depends on the robot, the world and the tick only, and the fault draws
// that withhold frames are made beforehand, in robot order.
// Geometric sensing (sensing.mode: geometric, GeometricSensor): no frame is
// rendered (a FrameRenderer given is not called); each robot's detections
// and obstacle reading are computed from the tick's truth and published in
// its stead, by the same pool, under the same faults.

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <random>
#include <vector>

#include "omniform/agents/live_object.h"
#include "omniform/agents/teammate_liveness.h"
#include "omniform/config/scenario_config.h"
#include "omniform/messages/messages.h"
#include "omniform/sim/geometric_sensor.h"
#include "omniform/sim/parallel_for.h"
#include "omniform/sim/realtime_pacer.h"
#include "omniform/sim/sim_world.h"

namespace omniform::sim {

/// Fills the frame robot `robot` sees at the world's current state
/// (docs/DESIGN.md "Simulator") and returns what was done to it, a pose_truth_t FRAME_* value
/// (FRAME_CLEAN, FRAME_TEARING, ...), published in that robot's POSE_TRUTH of
/// the tick; frame.utime/robot/tick are set by the agent. Called
/// concurrently for different robots (see SimulatorOptions).
using FrameRenderer = std::function<int8_t(int robot, const SimWorld& world, omniform_msgs::frame_t* frame)>;

struct SimulatorStats {
  int64_t ticks = 0;
  std::vector<uint64_t> missed_commands;   ///< per robot (index robot − 1)
  std::vector<uint64_t> dropped_commands;  ///< by drop/kill_link faults
  std::vector<uint64_t> withheld_frames;   ///< by drop/kill_link faults
  uint64_t stale_commands = 0;             ///< stamped with another tick (lockstep)
  std::vector<bool> lost;                  ///< per robot: its node's heartbeat is lost now
  double real_time_factor = 0.0;
  uint64_t realtime_overruns = 0;        ///< realtime: steps a whole period or more late (RealtimePacer)
  double realtime_dropped_lateness_s = 0.0;  ///< realtime: wall time given up at those overruns
  double realtime_max_lateness_s = 0.0;  ///< realtime: the latest step's lateness
};

struct SimulatorOptions {
  /// Threads rendering a tick's frames: the agent's own and render_threads − 1
  /// helpers (2: the two cores of the target machine); 1 renders the robots
  /// one after the other on the agent's thread, and a FrameRenderer that is
  /// not safe to call concurrently for different robots needs that.
  int render_threads = 2;
};

class SimulatorAgent final : public agents::LiveObject {
 public:
  /// `wall_clock` times the agent (deadlines, real time); simulated time is
  /// the world's. Throws what SimWorld throws for a bad world, and
  /// std::invalid_argument for render_threads < 1.
  SimulatorAgent(agents::Bus& bus, agents::Clock& wall_clock, const config::ScenarioConfig& scenario,
                 FrameRenderer renderer = nullptr, std::function<void()> on_finished = nullptr,
                 SimulatorOptions options = {});
  ~SimulatorAgent() override;

  /// A copy of the counters (thread-safe).
  SimulatorStats stats() const;
  /// True once the run reached its duration.
  bool finished() const { return finished_.load(); }

 private:
  struct PendingCommand {
    int64_t apply_at_us = 0;
    controllers::VelocityCommand command;
  };

  void OnStart() override;
  void OnCommand(const omniform_msgs::command_t& command);
  void CheckDeadline();
  void ArmRealtimeStep();
  void OnRealtimeDeadline();
  void Advance();
  void PublishTick();
  void PublishRobotTruth(int robot, int64_t utime, int8_t frame_corruption);
  void PublishObjectTruth(int64_t utime);
  /// Geometric sensing: the tick's truth and each of `sensed`'s (robot
  /// indices) detections and obstacle reading.
  void PublishSensed(int64_t utime, const std::vector<int>& sensed);
  /// A frame buffer nobody else holds any more, from a pool (so that a
  /// 614 KB frame is neither allocated nor copied per tick: subscribers in
  /// the process get this very object, and it comes back when they let go).
  std::shared_ptr<omniform_msgs::frame_t> FreeFrame();
  bool Awaited(int robot) const;
  bool FaultActive(config::FaultType type, int robot, double time_s, const config::FaultConfig** fault = nullptr) const;
  int64_t SimMicros() const { return tick_ * period_us_; }

  config::ScenarioConfig scenario_;
  SimWorld world_;
  FrameRenderer renderer_;
  std::unique_ptr<GeometricSensor> sensor_;  // sensing.mode geometric
  std::unique_ptr<ParallelFor> render_pool_;
  std::shared_ptr<agents::MessagePool<omniform_msgs::frame_t>> frame_pool_ =
      std::make_shared<agents::MessagePool<omniform_msgs::frame_t>>(
          agents::MessagePool<omniform_msgs::frame_t>::Reuse::kAsIs);
  std::function<void()> on_finished_;
  int64_t period_us_;
  int64_t tick_ = 0;
  int64_t published_at_wall_us_ = 0;
  int64_t started_at_wall_us_ = 0;
  RealtimePacer pacer_;
  TimerId realtime_timer_ = 0;
  std::vector<bool> answered_;             // lockstep: CMD of tick_ in
  size_t first_unanswered_ = 0;            // answered_[0 .. first_unanswered_) all true
  std::vector<int> consecutive_misses_;
  std::vector<controllers::VelocityCommand> latest_;
  std::vector<std::deque<PendingCommand>> delayed_;
  std::mt19937_64 rng_;
  agents::TeammateLiveness liveness_;  // of the robots' nodes, on wall time
  std::atomic<bool> finished_{false};
  mutable std::mutex stats_mutex_;
  SimulatorStats stats_;
};

}  // namespace omniform::sim
