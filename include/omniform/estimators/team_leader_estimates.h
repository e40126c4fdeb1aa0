#pragma once
// TeamLeaderEstimates: the followers' leader estimates from the centralized
// team localizer (§V-B) instead of their own EKFs (§V-A), for the runs of
// §VI-B.2 (Figs. 14–15: "the pure feedback controller used with the
// centralized observer"); config estimators.controller_input: team_localizer
// (DESIGN.md "Processes and data flow"). Runs on robot 1's node, beside the
// TeamLocalizerAgent; the followers' LeaderObservers are then not started.
//
// @system TeamLeaderEstimates
// @input  TEAM.POSE          (team_pose_t)       one per tick, poses in R1's frame
// @output R<j>.LEADER_ESTIMATE (leader_estimate_t) per TEAM.POSE, one per follower j and
//                                                 each of its leaders i, with the pose's tick
// @endsystem
//
// Relative state (RelativeStateFromTeamPose): with p_a = (x_a, y_a), θ_a the
// poses of leader i and follower j in R1's frame,
//   ρ = |p_i − p_j|,  β = wrap(atan2(y_i − y_j, x_i − x_j) − θ_j),  θ_i − θ_j wrapped,
// β being the leader's bearing in R_j's body frame, as the EKF's
// leader_estimate_t (the controllers derive ψ_ij and l_ij of P_j from them,
// controllers/relative_state.h). The localizer estimates poses, not
// velocities: leader_v and leader_omega are NaN (unknown), so every law runs
// without feed-forward, v_i = ω_i = 0 (pure feedback). The estimate carries
// no EKF state (state_size 0).
//
// A pair whose leader or follower pose the localizer did not solve this
// tick (`valid` false, absent, or not finite) is still published, so that
// the follower's controller completes the frame (lockstep: it answers frame
// k once all its leaders' estimates of k are in), with status LOST (or
// UNINITIALIZED before the pair's first valid pose) and NaN values: the mode
// logic sees that leader as lost, exactly as for a LOST EKF estimate.
// seconds_since_measurement: since the pair's last valid pose (NaN before).
//
// Units: metres, radians, seconds; utime in microseconds of the run's clock.

#include <atomic>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <utility>

#include "omniform/agents/live_object.h"
#include "omniform/messages/messages.h"

namespace omniform::estimators {

/// Leader i as follower j sees it (the header's equations).
struct TeamRelativeState {
  double range = 0.0;             ///< ρ [m], centre to centre
  double bearing = 0.0;           ///< β [rad] in (−π, π], leader's centre in R_j's body frame
  double relative_heading = 0.0;  ///< θ_i − θ_j [rad] in (−π, π]
};

/// The relative state of `leader` seen from `follower` (robot numbers 1 … n),
/// or nullopt when either pose is missing from `pose`, not valid or not
/// finite, or the two coincide (ρ = 0: no bearing).
std::optional<TeamRelativeState> RelativeStateFromTeamPose(const omniform_msgs::team_pose_t& pose, int follower,
                                                           int leader);

class TeamLeaderEstimates final : public agents::LiveObject {
 public:
  /// `leaders`: each follower j and the leaders its controller takes
  /// estimates of (estimators::LeadersOf). Subscribes to TEAM.POSE.
  TeamLeaderEstimates(agents::Bus& bus, agents::Clock& clock, std::map<int, std::set<int>> leaders);
  ~TeamLeaderEstimates() override;

  uint64_t published() const { return published_.load(); }
  /// Estimates published as not usable (a pose not solved).
  uint64_t unsolved() const { return unsolved_.load(); }

 private:
  void OnTeamPose(const omniform_msgs::team_pose_t& pose);

  std::map<int, std::set<int>> leaders_;
  std::map<std::pair<int, int>, int64_t> last_valid_utime_;  // (follower, leader)
  int64_t last_tick_ = -1;
  std::atomic<uint64_t> published_{0};
  std::atomic<uint64_t> unsolved_{0};
};

}  // namespace omniform::estimators
