#pragma once
// TeamLocalizerAgent: the live object around the centralized team localizer
// (§V-B, Figs. 9–10; the core is TeamLocalizer), on one node of the team.
// (The core owns the name TeamLocalizer; the agent's name() is "team_localizer".)
//
// @system TeamLocalizerAgent
// @input  R<r>.DETECTIONS (detections_t)  every robot r = 1 … n, one message a frame
// @output TEAM.POSE       (team_pose_t)   one message per tick: poses in R1's frame,
//                                         mode, scale, visibility matrix
// @endsystem
//
// Frame assembly: the detections of one tick (the simulator's step, carried
// by every message derived from its frame) are collected per robot. The tick
// is solved and published as soon as all n robots' detections of it are in;
// otherwise when `wait` has passed on the run's clock since the first of them
// arrived (in lockstep the simulated clock moves at the next tick), or at once
// when a detection of a later tick arrives. Each tick is published once, with
// its tick and the latest utime among its detections; a detection of a tick
// already published is kept for the next solve only.
//
// Robot r's contribution is its latest detections_t: entry (r, b) of the
// visibility matrix is its detection of teammate b (the best `quality` if
// several). A frame_rejected frame (the link corrupted it, 15–20 % of the
// frames in §VI) is not an occlusion: r's last accepted detections stand in
// for it while they are younger than stale_input_age (one frame is 1.5 cm
// of travel at the paper's speeds); dropping the row instead would put the
// team in pair-wise mode, or leave it unsolved, on every corrupted frame and
// for the localizer's visibility dwell after it. Not visible (every entry
// of row r false):
//  - stale input: r's latest accepted detections are older than
//    stale_input_age against the frame being solved (its vision stalled or
//    its link is lost), or r has sent none yet.
// Robot r may still be localized from the others' observations of it, as the
// core allows (pair-wise needs both directions, so usually it is not). A
// detection of an unknown teammate or of itself is ignored (counted); a
// message whose `robot` field does not match its channel is dropped.
// Malformed messages never reach the handlers: the Bus's guarded decode
// drops them.
//
// Units: metres, radians; utime in microseconds of the run's clock. Robot
// numbers are 1 … n on the wire, indices 0 … n − 1 in the core.

#include <array>
#include <cstdint>
#include <mutex>
#include <optional>

#include "omniform/agents/live_object.h"
#include "omniform/estimators/team_localizer.h"
#include "omniform/messages/messages.h"

namespace omniform::estimators {

struct TeamLocalizerAgentParams {
  int num_robots = 3;              ///< n, robots 1 … n, 2 ≤ n ≤ kMaxTeamSize
  TeamLocalizerParams localizer;
  double wait = 0.025;             ///< s of the run's clock (config estimators.team_localizer.wait_s)
  double stale_input_age = 0.25;   ///< s (config estimators.stale_input_age_s)

  /// Throws std::invalid_argument naming the first field out of range
  /// (including the localizer's, through TeamLocalizerParams::Validate).
  void Validate() const;
};

class TeamLocalizerAgent final : public agents::LiveObject {
 public:
  struct Stats {
    uint64_t frames = 0;             ///< detections_t taken
    uint64_t foreign_messages = 0;   ///< dropped: `robot` does not match the channel
    uint64_t late_frames = 0;        ///< of a tick already published (kept for the next solve)
    uint64_t ignored_detections = 0; ///< teammate outside 1 … n, or the observer itself
    uint64_t stale_rows = 0;         ///< robot-frames treated as not visible because stale or absent
    uint64_t solved_complete = 0;    ///< ticks solved with every robot's detections of that tick
    uint64_t solved_partial = 0;     ///< ticks solved after the wait or a later tick
    uint64_t published = 0;          ///< team_pose_t sent
  };

  /// Subscribes to R1 … Rn.DETECTIONS; Start() begins. Throws
  /// std::invalid_argument for bad params.
  TeamLocalizerAgent(agents::Bus& bus, agents::Clock& clock, TeamLocalizerAgentParams params);
  ~TeamLocalizerAgent() override;

  const TeamLocalizerAgentParams& params() const { return params_; }
  Stats stats() const;

 private:
  void OnDetections(int robot, const omniform_msgs::detections_t& frame);
  void StartPending(int64_t tick);
  bool PendingComplete() const;
  void SolvePending(bool complete);

  TeamLocalizerAgentParams params_;
  TeamLocalizer localizer_;
  int64_t wait_us_ = 0;
  int64_t stale_age_us_ = 0;
  std::array<std::optional<omniform_msgs::detections_t>, kMaxTeamSize> latest_{};  // by robot index
  std::array<std::optional<omniform_msgs::detections_t>, kMaxTeamSize> latest_accepted_{};  // not frame_rejected
  bool pending_ = false;
  int64_t pending_tick_ = 0;
  int64_t pending_utime_ = 0;
  TimerId wait_timer_ = 0;
  bool published_any_ = false;
  int64_t last_published_tick_ = 0;

  mutable std::mutex stats_mutex_;
  Stats stats_;
};

}  // namespace omniform::estimators
