#include "omniform/report/run_log.h"

#include <lcm/lcm-cpp.hpp>

#include <utility>

#include "omniform/messages/guarded_decode.h"

namespace omniform::report {

namespace {

template <typename Message>
bool Decode(const lcm::LogEvent& event, Message* out, RunLog* log) {
  if (messages::GuardedDecode(event.data, static_cast<size_t>(event.datalen), out) ==
      messages::DecodeStatus::kOk) {
    return true;
  }
  ++log->rejected_by_channel[event.channel];
  return false;
}

class EventSorter {
 public:
  explicit EventSorter(RunLog* log) : log_(log) {}

  void Take(const lcm::LogEvent& event) {
    const std::string& channel = event.channel;
    if (channel == messages::kSimClockChannel) {
      omniform_msgs::sim_clock_t m;
      if (Decode(event, &m, log_)) log_->clocks.push_back(m);
    } else if (channel == messages::kTeamFormationChannel) {
      omniform_msgs::formation_t m;
      if (Decode(event, &m, log_)) log_->formations.push_back(std::move(m));
    } else if (channel == messages::kTeamPoseChannel) {
      omniform_msgs::team_pose_t m;
      if (Decode(event, &m, log_)) log_->team_poses.push_back(std::move(m));
    } else if (channel == messages::kSimObjectTruthChannel) {
      omniform_msgs::object_truth_t m;
      if (Decode(event, &m, log_)) log_->object_truths.push_back(m);
    } else if (channel == messages::kSimRunInfoChannel) {
      omniform_msgs::run_info_t m;
      if (Decode(event, &m, log_) && !log_->run_info) log_->run_info = std::move(m);
    } else {
      int robot = 0;
      std::string suffix;
      if (!ParseRobotChannel(channel, &robot, &suffix) || !TakeRobotEvent(event, robot, suffix)) {
        ++log_->events_ignored;
      }
    }
  }

 private:
  // False when the channel is not one the report uses.
  bool TakeRobotEvent(const lcm::LogEvent& event, int robot, const std::string& suffix) {
    if (suffix == messages::kPoseTruth) {
      omniform_msgs::pose_truth_t m;
      if (Decode(event, &m, log_) && Owned(event, m.robot, robot)) log_->truths.push_back(m);
    } else if (suffix == messages::kCommand) {
      omniform_msgs::command_t m;
      if (Decode(event, &m, log_) && Owned(event, m.robot, robot)) log_->commands.push_back(m);
    } else if (suffix == messages::kMode) {
      omniform_msgs::mode_t m;
      if (Decode(event, &m, log_) && Owned(event, m.robot, robot)) log_->modes.push_back(std::move(m));
    } else if (suffix == messages::kLeaderEstimate) {
      omniform_msgs::leader_estimate_t m;
      if (Decode(event, &m, log_) && Owned(event, m.robot, robot)) log_->estimates.push_back(std::move(m));
    } else if (suffix == messages::kImage) {
      if (DecodeFrameEvent(event.data, event.datalen, robot, &frame_)) {
        log_->frames.push_back({frame_.utime, robot});
      } else {
        ++log_->rejected_by_channel[event.channel];
      }
    } else if (suffix == messages::kDetections) {
      omniform_msgs::detections_t m;
      if (Decode(event, &m, log_) && Owned(event, m.robot, robot)) {
        log_->detections.push_back({m.utime, robot, m.tick, m.frame_rejected != 0});
      }
    } else {
      return false;
    }
    return true;
  }

  // A message on R<i>.* must be about robot i.
  bool Owned(const lcm::LogEvent& event, int32_t message_robot, int channel_robot) {
    if (message_robot == channel_robot) return true;
    ++log_->rejected_by_channel[event.channel];
    return false;
  }

  RunLog* log_;
  omniform_msgs::frame_t frame_;  // reused: frames are large
};

}  // namespace

int64_t RunLog::RejectedCount() const {
  int64_t total = 0;
  for (const auto& [channel, count] : rejected_by_channel) total += count;
  return total;
}

bool DecodeFrameEvent(const void* data, int32_t size, int channel_robot, omniform_msgs::frame_t* frame) {
  return size >= 0 &&
         messages::GuardedDecode(data, static_cast<size_t>(size), frame) == messages::DecodeStatus::kOk &&
         frame->robot == channel_robot;
}

RunLog ReadRunLog(const std::string& path) {
  RunLog log;
  log.path = path;
  EventSorter sorter(&log);
  LogWalkSummary summary = WalkLogEvents(path, [&sorter](const lcm::LogEvent& event) { sorter.Take(event); });
  log.events_read = summary.events_read;
  log.problems = std::move(summary.problems);
  log.bytes_skipped = summary.bytes_skipped;
  if (log.events_read == 0) {
    throw ReportInputError(path + ": not an LCM log (no readable event" +
                           (log.problems.empty() ? std::string(", the file is empty)") : "; " + log.problems.front() + ")"));
  }
  return log;
}

}  // namespace omniform::report
