#include "omniform/report/run_log_collector.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <memory>
#include <string>
#include <thread>

namespace omniform::report {

RunLogCollector::RunLogCollector(agents::Bus& bus, agents::Clock& clock, const std::vector<int>& robots)
    : LiveObject("run_log_collector", bus, clock) {
  Subscribe<omniform_msgs::sim_clock_t>(messages::kSimClockChannel, [this](const omniform_msgs::sim_clock_t& m) {
    ++log_.events_read;
    log_.clocks.push_back(m);
  });
  Subscribe<omniform_msgs::formation_t>(messages::kTeamFormationChannel, [this](const omniform_msgs::formation_t& m) {
    ++log_.events_read;
    log_.formations.push_back(m);
  });
  Subscribe<omniform_msgs::team_pose_t>(messages::kTeamPoseChannel, [this](const omniform_msgs::team_pose_t& m) {
    ++log_.events_read;
    log_.team_poses.push_back(m);
  });
  Subscribe<omniform_msgs::object_truth_t>(messages::kSimObjectTruthChannel, [this](const omniform_msgs::object_truth_t& m) {
    ++log_.events_read;
    log_.object_truths.push_back(m);
  });
  Subscribe<omniform_msgs::run_info_t>(messages::kSimRunInfoChannel, [this](const omniform_msgs::run_info_t& m) {
    ++log_.events_read;
    if (!log_.run_info) log_.run_info = m;
  });
  for (const int robot : robots) {
    const auto channel = [robot](const char* suffix) { return messages::RobotChannel(robot, suffix); };
    Subscribe<omniform_msgs::pose_truth_t>(channel(messages::kPoseTruth), [this, robot, name = channel(messages::kPoseTruth)](
                                                               const omniform_msgs::pose_truth_t& m) { Keep(m, robot, name, &log_.truths); });
    Subscribe<omniform_msgs::command_t>(channel(messages::kCommand), [this, robot, name = channel(messages::kCommand)](
                                                          const omniform_msgs::command_t& m) { Keep(m, robot, name, &log_.commands); });
    Subscribe<omniform_msgs::mode_t>(channel(messages::kMode), [this, robot, name = channel(messages::kMode)](const omniform_msgs::mode_t& m) {
      Keep(m, robot, name, &log_.modes);
    });
    Subscribe<omniform_msgs::leader_estimate_t>(channel(messages::kLeaderEstimate),
                                 [this, robot, name = channel(messages::kLeaderEstimate)](const omniform_msgs::leader_estimate_t& m) {
                                   Keep(m, robot, name, &log_.estimates);
                                 });
    // Frames and detections reduced as ReadRunLog() reduces them: no pixels.
    Subscribe<omniform_msgs::frame_t>(channel(messages::kImage), [this, robot, name = channel(messages::kImage)](const omniform_msgs::frame_t& m) {
      ++log_.events_read;
      if (m.robot != robot) {
        ++log_.rejected_by_channel[name];
        return;
      }
      log_.frames.push_back({m.utime, robot});
    });
    Subscribe<omniform_msgs::detections_t>(channel(messages::kDetections),
                            [this, robot, name = channel(messages::kDetections)](const omniform_msgs::detections_t& m) {
                              ++log_.events_read;
                              if (m.robot != robot) {
                                ++log_.rejected_by_channel[name];
                                return;
                              }
                              log_.detections.push_back({m.utime, robot, m.tick, m.frame_rejected != 0});
                            });
  }
}

RunLogCollector::~RunLogCollector() { Stop(); }

template <typename Message>
void RunLogCollector::Keep(const Message& message, int channel_robot, const std::string& channel,
                           std::vector<Message>* into) {
  ++log_.events_read;
  // A message on R<i>.* must be about robot i (as ReadRunLog checks).
  if (message.robot != channel_robot) {
    ++log_.rejected_by_channel[channel];
    return;
  }
  into->push_back(message);
}

bool RunLogCollector::Drain(double timeout_s) {
  if (!running()) return false;
  // Through LCM, what is already published may still be with the dispatch
  // thread; in-process, it is in the mailbox when Publish returns.
  if (!bus().direct()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  auto taken = std::make_shared<std::promise<void>>();
  std::future<void> done = taken->get_future();
  Post([taken] { taken->set_value(); });  // behind everything queued so far
  return done.wait_for(std::chrono::duration<double>(timeout_s)) == std::future_status::ready;
}

const RunLog& RunLogCollector::log() const {
  if (running()) {
    std::fprintf(stderr, "RunLogCollector::log() called while the collector runs\n");
    std::abort();
  }
  return log_;
}

}  // namespace omniform::report
