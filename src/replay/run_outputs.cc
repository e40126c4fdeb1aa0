#include "omniform/replay/run_outputs.h"

#include "omniform/messages/guarded_decode.h"

namespace omniform::replay {

namespace {

template <typename Message>
bool Decode(const void* data, size_t size, Message* out, RunOutputs* outputs) {
  if (messages::GuardedDecode(data, size, out) == messages::DecodeStatus::kOk) return true;
  ++outputs->rejected;
  return false;
}

template <typename Map, typename Key, typename Message>
void File(Map* map, const Key& key, Message&& message, RunOutputs* outputs) {
  if (!map->emplace(key, std::forward<Message>(message)).second) ++outputs->duplicates;
}

}  // namespace

bool RunOutputs::Take(const std::string& channel, const void* data, size_t size) {
  if (channel == messages::kTeamFormationChannel) {
    omniform_msgs::formation_t m;
    if (Decode(data, size, &m, this)) File(&formations, m.seq, std::move(m), this);
    return true;
  }
  if (channel == messages::kTeamPoseChannel) {
    omniform_msgs::team_pose_t m;
    if (Decode(data, size, &m, this)) File(&team_poses, m.tick, std::move(m), this);
    return true;
  }
  int robot = 0;
  std::string suffix;
  if (!messages::ParseRobotChannel(channel, &robot, &suffix)) return false;
  const auto owned = [&](int32_t message_robot) {
    if (message_robot == robot) return true;
    ++rejected;
    return false;
  };
  if (suffix == messages::kCommand) {
    omniform_msgs::command_t m;
    if (Decode(data, size, &m, this) && owned(m.robot)) File(&robots[robot].commands, m.tick, m, this);
  } else if (suffix == messages::kMode) {
    omniform_msgs::mode_t m;
    if (Decode(data, size, &m, this) && owned(m.robot)) File(&robots[robot].modes, m.tick, std::move(m), this);
  } else if (suffix == messages::kDetections) {
    omniform_msgs::detections_t m;
    if (Decode(data, size, &m, this) && owned(m.robot)) File(&robots[robot].detections, m.tick, std::move(m), this);
  } else if (suffix == messages::kObstacle) {
    omniform_msgs::obstacle_t m;
    if (Decode(data, size, &m, this) && owned(m.robot)) File(&robots[robot].obstacles, m.tick, m, this);
  } else if (suffix == messages::kLeaderEstimate) {
    omniform_msgs::leader_estimate_t m;
    if (Decode(data, size, &m, this) && owned(m.robot)) {
      File(&robots[robot].estimates, std::make_pair(m.tick, static_cast<int>(m.leader)), std::move(m), this);
    }
  } else {
    return false;
  }
  return true;
}

}  // namespace omniform::replay
