// LiveViewAgent (live_view_agent.h).
#include "omniform/report/live_view_agent.h"

#include <memory>
#include <string>
#include <utility>

namespace omniform::report {

namespace {

/// Small messages waiting per subscription before the oldest is dropped;
/// frames: one (the newest).
constexpr size_t kMaxQueuedSmall = 8, kMaxQueuedFrames = 1;

}  // namespace

LiveViewAgent::LiveViewAgent(agents::Bus& bus, agents::Clock& clock, LiveViewModel& model, std::vector<int> robots)
    : LiveObject("live_view", bus, clock), model_(model) {
  if (robots.empty()) {
    for (int robot = 1; robot <= kMaxLiveRobots; ++robot) robots.push_back(robot);
  }
  const agents::SubscribeOptions small{kMaxQueuedSmall}, frames{kMaxQueuedFrames};
  subscriptions_.push_back(Subscribe<omniform_msgs::sim_clock_t>(
      messages::kSimClockChannel, [this](const omniform_msgs::sim_clock_t& m) { model_.TakeClock(m); }, small));
  subscriptions_.push_back(Subscribe<omniform_msgs::run_info_t>(
      messages::kSimRunInfoChannel, [this](const omniform_msgs::run_info_t& m) { model_.TakeRunInfo(m); }, small));
  subscriptions_.push_back(Subscribe<omniform_msgs::team_pose_t>(
      messages::kTeamPoseChannel, [this](const omniform_msgs::team_pose_t& m) { model_.TakeTeamPose(m); }, small));
  subscriptions_.push_back(Subscribe<omniform_msgs::formation_t>(
      messages::kTeamFormationChannel, [this](const omniform_msgs::formation_t& m) { model_.TakeFormation(m); },
      small));
  for (const int robot : robots) {
    subscriptions_.push_back(Subscribe<omniform_msgs::pose_truth_t>(
        messages::RobotChannel(robot, messages::kPoseTruth),
        [this, robot](const omniform_msgs::pose_truth_t& m) { model_.TakeTruth(m, robot); }, small));
    subscriptions_.push_back(Subscribe<omniform_msgs::mode_t>(
        messages::RobotChannel(robot, messages::kMode),
        [this, robot](const omniform_msgs::mode_t& m) { model_.TakeMode(m, robot); }, small));
    // The bus hands a handler a reference to its shared message; one copy
    // here (on this thread, not the publisher's) lets the model keep it.
    subscriptions_.push_back(Subscribe<omniform_msgs::frame_t>(
        messages::RobotChannel(robot, messages::kImage),
        [this, robot](const omniform_msgs::frame_t& m) {
          model_.TakeFrame(std::make_shared<const omniform_msgs::frame_t>(m), robot);
        },
        frames));
  }
}

LiveViewAgent::~LiveViewAgent() { Stop(); }

uint64_t LiveViewAgent::MailboxDrops() const {
  uint64_t drops = 0;
  for (const auto id : subscriptions_) drops += bus().dropped(id);
  return drops;
}

}  // namespace omniform::report
