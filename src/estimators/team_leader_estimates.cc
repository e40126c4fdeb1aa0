#include "omniform/estimators/team_leader_estimates.h"

#include <cmath>
#include <limits>

#include "omniform/estimators/angles.h"

namespace omniform::estimators {
namespace {

const omniform_msgs::robot_pose_t* PoseOf(const omniform_msgs::team_pose_t& pose, int robot) {
  for (const omniform_msgs::robot_pose_t& p : pose.poses) {
    if (p.robot == robot) return &p;
  }
  return nullptr;
}

bool Usable(const omniform_msgs::robot_pose_t* p) {
  return p != nullptr && p->valid && std::isfinite(p->x) && std::isfinite(p->y) && std::isfinite(p->theta);
}

}  // namespace

std::optional<TeamRelativeState> RelativeStateFromTeamPose(const omniform_msgs::team_pose_t& pose, int follower,
                                                           int leader) {
  const omniform_msgs::robot_pose_t* j = PoseOf(pose, follower);
  const omniform_msgs::robot_pose_t* i = PoseOf(pose, leader);
  if (!Usable(i) || !Usable(j)) return std::nullopt;
  const double dx = i->x - j->x, dy = i->y - j->y;
  const double range = std::hypot(dx, dy);
  if (!(range > 0.0)) return std::nullopt;
  TeamRelativeState state;
  state.range = range;
  state.bearing = WrapAngle(std::atan2(dy, dx) - j->theta);
  state.relative_heading = WrapAngle(i->theta - j->theta);
  return state;
}

TeamLeaderEstimates::TeamLeaderEstimates(agents::Bus& bus, agents::Clock& clock, std::map<int, std::set<int>> leaders)
    : LiveObject("team_leader_estimates", bus, clock), leaders_(std::move(leaders)) {
  Subscribe<omniform_msgs::team_pose_t>(messages::kTeamPoseChannel,
                                        [this](const omniform_msgs::team_pose_t& pose) { OnTeamPose(pose); });
}

TeamLeaderEstimates::~TeamLeaderEstimates() { Stop(); }

void TeamLeaderEstimates::OnTeamPose(const omniform_msgs::team_pose_t& pose) {
  // The localizer publishes each tick once, in order; a repeat or an older
  // tick would give a follower two answers for one frame.
  if (pose.tick <= last_tick_) return;
  last_tick_ = pose.tick;
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  for (const auto& [follower, leaders] : leaders_) {
    for (int leader : leaders) {
      omniform_msgs::leader_estimate_t e{};
      e.utime = pose.utime;
      e.robot = follower;
      e.leader = leader;
      e.tick = pose.tick;
      e.leader_v = kNaN;  // the localizer estimates no velocities: pure feedback
      e.leader_omega = kNaN;
      e.state_size = 0;
      const std::optional<TeamRelativeState> state = RelativeStateFromTeamPose(pose, follower, leader);
      const auto last = last_valid_utime_.find({follower, leader});
      if (state) {
        e.status = omniform_msgs::leader_estimate_t::STATUS_TRACKING;
        e.rho = state->range;
        e.beta = state->bearing;
        e.relative_heading = state->relative_heading;
        e.seconds_since_measurement = 0.0;
        last_valid_utime_[{follower, leader}] = pose.utime;
      } else {
        e.status = last == last_valid_utime_.end() ? omniform_msgs::leader_estimate_t::STATUS_UNINITIALIZED
                                                   : omniform_msgs::leader_estimate_t::STATUS_LOST;
        e.rho = e.beta = e.relative_heading = kNaN;
        e.seconds_since_measurement =
            last == last_valid_utime_.end() ? kNaN : static_cast<double>(pose.utime - last->second) * 1e-6;
        unsolved_.fetch_add(1);
      }
      if (Publish(messages::RobotChannel(follower, messages::kLeaderEstimate), e)) published_.fetch_add(1);
    }
  }
}

}  // namespace omniform::estimators
