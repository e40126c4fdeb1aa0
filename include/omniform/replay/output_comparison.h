#pragma once
// CompareOutputs: where a replay's outputs differ from a log's (a pure
// function of two RunOutputs; no I/O).
//
// Per replayed robot i and channel — R<i>.CMD, R<i>.MODE, R<i>.DETECTIONS,
// R<i>.OBSTACLE, R<i>.LEADER_ESTIMATE — every key (tick, or (tick, leader))
// in scope is compared: present on one side only is a difference ("missing
// in the replay" / "not in the log"), present on both is compared field by
// field, doubles bit for bit (so −0 ≠ +0, and a NaN equals the same NaN):
//  - CMD: v, ω, saturated;
//  - MODE: mode, previous, guard, and V (lyapunov_valid, lyapunov);
//  - DETECTIONS: frame_rejected, then each detection's every field, in order;
//  - OBSTACLE: valid, nearest point, distance, direction, collision;
//  - LEADER_ESTIMATE: status, ρ, β, θi−θj, v, ω, seconds_since_measurement,
//    state and covariance.
// utime, tick and seq are not compared: they are the key or the inputs'.
// With `team` set (robot 1 replayed): TEAM.FORMATION by seq (shape, scale,
// edges with their desired values; the tick of a change) for seqs whose
// first message is in the tick scope of robot 1, and TEAM.POSE by tick.
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "omniform/replay/run_outputs.h"

namespace omniform::replay {

struct ComparisonScope {
  /// Robot → the ticks replayed for it (fed and closed in the log).
  std::map<int, std::set<int64_t>> ticks;
  bool team = false;  ///< compare TEAM.FORMATION and TEAM.POSE (robot 1's)
};

/// The verdict on one channel of one robot (robot 0: a TEAM channel).
struct ChannelDiff {
  int robot = 0;
  std::string channel;        ///< e.g. "R2.CMD"
  int64_t compared = 0;       ///< keys looked at (union of both sides in scope)
  int64_t differing = 0;      ///< of those, keys that differ
  int64_t first_tick = -1;    ///< tick of the first differing key, -1 if none
  std::string first_detail;   ///< what differs there, e.g. "v 0.3 vs 0.30000000000000004"
};

/// One ChannelDiff per channel in scope, robots in increasing order.
std::vector<ChannelDiff> CompareOutputs(const RunOutputs& logged, const RunOutputs& replayed,
                                        const ComparisonScope& scope);

/// True when every ChannelDiff has differing == 0.
bool Identical(const std::vector<ChannelDiff>& diffs);

}  // namespace omniform::replay
