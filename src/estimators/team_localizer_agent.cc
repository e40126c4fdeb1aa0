#include "omniform/estimators/team_localizer_agent.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace omniform::estimators {
namespace {

int64_t Micros(double seconds) { return static_cast<int64_t>(std::llround(seconds * 1e6)); }

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("TeamLocalizerAgentParams." + what);
}

size_t Index(int robot) { return static_cast<size_t>(robot - 1); }

TeamLocalizerAgentParams Validated(TeamLocalizerAgentParams params) {
  params.Validate();
  return params;
}

}  // namespace

void TeamLocalizerAgentParams::Validate() const {
  Require(num_robots >= 2 && num_robots <= kMaxTeamSize,
          "num_robots = " + std::to_string(num_robots) + ": expected 2 … " + std::to_string(kMaxTeamSize));
  Require(std::isfinite(wait) && wait > 0, "wait = " + std::to_string(wait) + ": expected a finite value > 0 [s]");
  Require(std::isfinite(stale_input_age) && stale_input_age > 0,
          "stale_input_age = " + std::to_string(stale_input_age) + ": expected a finite value > 0 [s]");
  localizer.Validate();
}

TeamLocalizerAgent::TeamLocalizerAgent(agents::Bus& bus, agents::Clock& clock, TeamLocalizerAgentParams params)
    : LiveObject("team_localizer", bus, clock),
      params_(Validated(std::move(params))),
      localizer_(params_.localizer),
      wait_us_(std::max<int64_t>(1, Micros(params_.wait))),
      stale_age_us_(Micros(params_.stale_input_age)) {
  for (int robot = 1; robot <= params_.num_robots; ++robot) {
    Subscribe<omniform_msgs::detections_t>(
        messages::RobotChannel(robot, messages::kDetections),
        [this, robot](const omniform_msgs::detections_t& frame) { OnDetections(robot, frame); });
  }
}

TeamLocalizerAgent::~TeamLocalizerAgent() { Stop(); }

TeamLocalizerAgent::Stats TeamLocalizerAgent::stats() const {
  std::lock_guard lock(stats_mutex_);
  return stats_;
}

void TeamLocalizerAgent::OnDetections(int robot, const omniform_msgs::detections_t& frame) {
  if (frame.robot != robot) {
    std::lock_guard lock(stats_mutex_);
    ++stats_.foreign_messages;
    return;
  }
  {
    std::lock_guard lock(stats_mutex_);
    ++stats_.frames;
  }
  std::optional<omniform_msgs::detections_t>& latest = latest_[Index(robot)];
  const bool late = (published_any_ && frame.tick <= last_published_tick_) || (pending_ && frame.tick < pending_tick_);
  if (late) {
    {
      std::lock_guard lock(stats_mutex_);
      ++stats_.late_frames;
    }
    if (!latest || frame.utime > latest->utime) latest = frame;
    std::optional<omniform_msgs::detections_t>& accepted = latest_accepted_[Index(robot)];
    if (!frame.frame_rejected && (!accepted || frame.utime > accepted->utime)) accepted = frame;
    return;
  }
  if (pending_ && frame.tick > pending_tick_) SolvePending(false);  // a later frame supersedes it
  if (!pending_) StartPending(frame.tick);
  latest = frame;
  if (!frame.frame_rejected) latest_accepted_[Index(robot)] = frame;
  pending_utime_ = std::max(pending_utime_, frame.utime);
  if (PendingComplete()) SolvePending(true);
}

void TeamLocalizerAgent::StartPending(int64_t tick) {
  pending_ = true;
  pending_tick_ = tick;
  pending_utime_ = INT64_MIN;
  wait_timer_ = AddTimer(
      wait_us_,
      [this] {
        if (pending_) SolvePending(false);
      },
      NowMicros() + wait_us_);
}

bool TeamLocalizerAgent::PendingComplete() const {
  for (int robot = 1; robot <= params_.num_robots; ++robot) {
    const auto& latest = latest_[Index(robot)];
    if (!latest || latest->tick != pending_tick_) return false;
  }
  return true;
}

void TeamLocalizerAgent::SolvePending(bool complete) {
  CancelTimer(wait_timer_);
  pending_ = false;
  const int n = params_.num_robots;
  TeamObservations observations(n);
  std::array<float, kMaxTeamSize * kMaxTeamSize> best_quality{};
  uint64_t stale_rows = 0, ignored = 0;
  for (int robot = 1; robot <= n; ++robot) {
    // The last accepted frame stands in for a rejected one (header comment).
    const auto& latest = latest_accepted_[Index(robot)];
    if (!latest || pending_utime_ - latest->utime > stale_age_us_) {
      ++stale_rows;
      continue;
    }
    for (const omniform_msgs::detection_t& d : latest->detections) {
      if (d.teammate < 1 || d.teammate > n || d.teammate == robot) {
        ++ignored;
        continue;
      }
      const size_t entry = Index(robot) * kMaxTeamSize + Index(d.teammate);
      if (observations.at(robot - 1, d.teammate - 1).seen && !(d.quality > best_quality[entry])) continue;
      best_quality[entry] = d.quality;
      observations.SetBearing(robot - 1, d.teammate - 1, d.bearing, d.range, d.range_sigma, d.bearing_sigma);
    }
  }
  const TeamPoseEstimate estimate = localizer_.Solve(observations);

  omniform_msgs::team_pose_t pose{};
  pose.utime = pending_utime_;
  pose.tick = pending_tick_;
  pose.mode = static_cast<int8_t>(estimate.mode);
  pose.scale = estimate.scale;
  pose.num_robots = static_cast<int16_t>(n);
  pose.poses.resize(static_cast<size_t>(n));
  pose.visible.assign(static_cast<size_t>(n), std::vector<int8_t>(static_cast<size_t>(n), 0));
  for (int b = 0; b < n; ++b) {
    const LocalizedRobot& robot = estimate.robots[static_cast<size_t>(b)];
    omniform_msgs::robot_pose_t& out = pose.poses[static_cast<size_t>(b)];
    out.robot = b + 1;
    out.valid = robot.valid;
    out.x = robot.x;
    out.y = robot.y;
    out.theta = robot.theta;
    out.sigma_xy = robot.sigma_xy;
    for (int a = 0; a < n; ++a) {
      if (a != b) pose.visible[static_cast<size_t>(a)][static_cast<size_t>(b)] = observations.DirectionUsable(a, b);
    }
  }
  published_any_ = true;
  last_published_tick_ = pending_tick_;
  {
    std::lock_guard lock(stats_mutex_);
    stats_.stale_rows += stale_rows;
    stats_.ignored_detections += ignored;
    ++(complete ? stats_.solved_complete : stats_.solved_partial);
  }
  if (Publish(messages::kTeamPoseChannel, pose)) {
    std::lock_guard lock(stats_mutex_);
    ++stats_.published;
  }
}

}  // namespace omniform::estimators
