// What the tool tests read back from a run's LCM log: truth per tick, modes,
// commands, and the event times (the run's clock when the recorder got the
// message: simulated time in formation_sim's logs; log_recorder.h).
#pragma once

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "omniform/controllers/relative_state.h"
#include "omniform/messages/guarded_decode.h"
#include "omniform/messages/messages.h"

namespace omniform::testing {

struct LoggedMode {
  int64_t event_us = 0;  // when the recorder got it (the run's clock)
  omniform_msgs::mode_t mode;
};

struct LoggedRun {
  std::map<int64_t, std::map<int, omniform_msgs::pose_truth_t>> truth;  // tick -> robot -> pose
  std::map<std::string, int> channels;
  std::map<int, std::vector<std::string>> modes;
  std::map<int, std::vector<LoggedMode>> mode_events;
  std::map<std::string, int64_t> last_event_us;  // per channel
  int commands = 0;
};

inline LoggedRun ReadLog(const std::string& path) {
  LoggedRun run;
  lcm::LogFile log(path, "r");
  EXPECT_TRUE(log.good()) << path;
  while (const lcm::LogEvent* event = log.readNextEvent()) {
    ++run.channels[event->channel];
    run.last_event_us[event->channel] = event->timestamp;
    const auto size = static_cast<size_t>(event->datalen);
    omniform_msgs::pose_truth_t truth;
    omniform_msgs::mode_t mode;
    omniform_msgs::command_t command;
    if (messages::GuardedDecode(event->data, size, &truth) == messages::DecodeStatus::kOk) {
      run.truth[truth.tick][truth.robot] = truth;
    } else if (messages::GuardedDecode(event->data, size, &mode) == messages::DecodeStatus::kOk) {
      run.modes[mode.robot].push_back(mode.mode);
      run.mode_events[mode.robot].push_back({event->timestamp, mode});
    } else if (messages::GuardedDecode(event->data, size, &command) == messages::DecodeStatus::kOk) {
      ++run.commands;
    }
  }
  return run;
}

inline controllers::Pose PoseOf(const omniform_msgs::pose_truth_t& t) { return {t.x, t.y, t.theta}; }

/// The largest relative error of the paper triangle's separations
/// (configs/paper_switching.yaml: l12 = l13 = 0.915 m to P_j, l23 = 1.0 m,
/// d = 0.1 m) over the ticks from `from_tick` on.
inline double WorstTriangleError(const LoggedRun& run, int64_t from_tick) {
  const double d = 0.1;
  double worst = 0.0;
  for (const auto& [tick, poses] : run.truth) {
    if (tick < from_tick || poses.size() < 3) continue;
    const double l12 = controllers::SeparationBearingFromPoses(PoseOf(poses.at(1)), PoseOf(poses.at(2)), d).separation;
    const double l13 = controllers::SeparationBearingFromPoses(PoseOf(poses.at(1)), PoseOf(poses.at(3)), d).separation;
    const double l23 = controllers::SeparationBearingFromPoses(PoseOf(poses.at(2)), PoseOf(poses.at(3)), d).separation;
    worst = std::max({worst, std::abs(l12 - 0.9148) / 0.9148, std::abs(l13 - 0.9148) / 0.9148, std::abs(l23 - 1.0)});
  }
  return worst;
}

/// The worst error of R2's SB12C slot over [from_tick, to_tick): separation
/// |l12 − l_d| / l_d and bearing |ψ12 − ψ_d| [rad] against the paper
/// triangle's (R2 at (−0.866, 0.5) m from R1, headings equal; d = 0.1 m).
struct SlotError {
  double separation = 0.0;
  double bearing = 0.0;
};
inline SlotError WorstR2SlotError(const LoggedRun& run, int64_t from_tick, int64_t to_tick) {
  const double d = 0.1;
  const auto desired = controllers::SeparationBearingFromPoses({0, 0, 0}, {-0.866, 0.5, 0}, d);
  SlotError worst;
  for (const auto& [tick, poses] : run.truth) {
    if (tick < from_tick || tick >= to_tick || poses.count(1) == 0 || poses.count(2) == 0) continue;
    const auto state = controllers::SeparationBearingFromPoses(PoseOf(poses.at(1)), PoseOf(poses.at(2)), d);
    worst.separation = std::max(worst.separation, std::abs(state.separation - desired.separation) / desired.separation);
    worst.bearing = std::max(worst.bearing, std::abs(std::remainder(state.bearing - desired.bearing, 2 * 3.14159265358979323846)));
  }
  return worst;
}

/// Every robot's mode changes, "t=<tick time> <mode> (<guard>)", one per
/// line: what a failing run's assertion prints.
inline std::string ModeHistory(const LoggedRun& run) {
  std::string text;
  for (const auto& [robot, events] : run.mode_events) {
    for (const LoggedMode& m : events) {
      text += "R" + std::to_string(robot) + " t=" + std::to_string(static_cast<double>(m.mode.utime) * 1e-6) + " " +
              m.mode.mode + " (" + m.mode.guard + ")\n";
    }
  }
  return text;
}

/// Ticks on which robot `robot` (0: any) touched something.
inline int ContactTicks(const LoggedRun& run, int robot = 0, int64_t from_tick = 0) {
  int ticks = 0;
  for (const auto& [tick, poses] : run.truth) {
    if (tick < from_tick) continue;
    bool touched = false;
    for (const auto& [r, pose] : poses) touched = touched || ((robot == 0 || r == robot) && pose.in_contact);
    ticks += touched;
  }
  return ticks;
}

}  // namespace omniform::testing
