#pragma once
// RunOutputs: what the nodes of a run published, filed by robot and tick —
// the same container for the outputs read from a log and for those a replay
// produces, so that the two compare key by key (output_comparison.h).
//
// Per robot i: R<i>.CMD, R<i>.MODE, R<i>.DETECTIONS, R<i>.OBSTACLE by tick,
// R<i>.LEADER_ESTIMATE by (tick, leader). Team: TEAM.FORMATION by seq (the
// first message of each seq: the change itself, not the once-a-second
// repeats, whose tick field says only how far the coordinator had got) and
// TEAM.POSE by tick. A second message for a key already filed is counted in
// `duplicates`, not filed. Every message enters through Take(), which decodes
// through messages::GuardedDecode() and refuses (counts) what does not decode
// or whose `robot` field disagrees with the channel.
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <utility>

#include "omniform/messages/messages.h"

namespace omniform::replay {

struct RobotOutputs {
  std::map<int64_t, omniform_msgs::command_t> commands;        ///< R<i>.CMD by tick
  std::map<int64_t, omniform_msgs::mode_t> modes;              ///< R<i>.MODE by tick
  std::map<int64_t, omniform_msgs::detections_t> detections;   ///< R<i>.DETECTIONS by tick
  std::map<int64_t, omniform_msgs::obstacle_t> obstacles;      ///< R<i>.OBSTACLE by tick
  /// R<i>.LEADER_ESTIMATE by (tick, leader).
  std::map<std::pair<int64_t, int>, omniform_msgs::leader_estimate_t> estimates;
};

struct RunOutputs {
  std::map<int, RobotOutputs> robots;
  std::map<int32_t, omniform_msgs::formation_t> formations;    ///< TEAM.FORMATION by seq, the first of each
  std::map<int64_t, omniform_msgs::team_pose_t> team_poses;    ///< TEAM.POSE by tick
  int64_t duplicates = 0;
  int64_t rejected = 0;

  /// Files the message `data[0, size)` on `channel` if the channel is one of
  /// the above; returns false for any other channel. Never throws.
  bool Take(const std::string& channel, const void* data, size_t size);
};

}  // namespace omniform::replay
