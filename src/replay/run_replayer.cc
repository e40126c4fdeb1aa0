#include "omniform/replay/run_replayer.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <chrono>
#include <memory>
#include <set>
#include <stdexcept>

#include "omniform/agents/bus.h"
#include "omniform/agents/clock.h"
#include "omniform/messages/guarded_decode.h"
#include "omniform/nodes/robot_node.h"
#include "omniform/replay/log_event_reader.h"
#include "output_collector.h"

namespace omniform::replay {

namespace {

constexpr double kDrainTimeoutS = 10.0;
constexpr double kHeartbeatRelayS = 0.1;  // well under any run.teammate_lost_after

using SteadyClock = std::chrono::steady_clock;

/// One replayed robot: its private bus and clock, its node, its collector.
struct ReplayedRobot {
  int robot = 0;
  std::unique_ptr<agents::Bus> bus;
  agents::SimulatedClock clock;
  std::unique_ptr<OutputCollector> collector;
  std::unique_ptr<nodes::RobotNode> node;
  std::string relayed_shape;  // the formation this robot's controller has (followers)
  int unanswered = 0;         // ticks whose awaited answer did not come in time
};

/// What the replayer waits for from one robot on one tick (run_replayer.h).
struct Awaited {
  ReplayedRobot* robot = nullptr;
  bool command = true;  // its R<i>.CMD; false: its own R<i>.DETECTIONS (inputs missing)
};

/// Whether the logged frame `bytes` (R<i>.IMAGE) is a JPEG that does not
/// decode. The image is decoded at an eighth of its size: libjpeg still
/// parses every header and the whole entropy-coded stream, at a third of
/// the cost of the full decode the robot's perception does.
bool UndecodableJpeg(const std::vector<uint8_t>& bytes, omniform_msgs::frame_t* frame) {
  if (messages::GuardedDecode(bytes.data(), bytes.size(), frame) != messages::DecodeStatus::kOk) return false;
  if (frame->format != omniform_msgs::frame_t::FORMAT_JPEG || frame->size <= 0) return false;
  try {
    const cv::Mat data(1, static_cast<int>(frame->data.size()), CV_8UC1, frame->data.data());
    return cv::imdecode(data, cv::IMREAD_REDUCED_GRAYSCALE_8).empty();
  } catch (const cv::Exception&) {
    return true;
  }
}

std::chrono::nanoseconds Seconds(double s) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(s));
}

/// A RUNNING heartbeat of `robot`, for a log that holds none of it yet.
omniform_msgs::heartbeat_t StandInHeartbeat(int robot, const LoggedTick& tick) {
  omniform_msgs::heartbeat_t beat{};
  beat.utime = tick.utime;
  beat.robot = robot;
  beat.seq = tick.tick;
  beat.process = "formation_replay";
  beat.state = omniform_msgs::heartbeat_t::STATE_RUNNING;
  return beat;
}

/// Teammates' liveness is judged on the wall clock: each other robot's latest
/// heartbeat logged before `tick` (a stand-in where none is), to `r`'s bus.
void PublishHeartbeats(ReplayedRobot& r, const LoggedTick& tick, int robot_count) {
  for (int other = 1; other <= robot_count; ++other) {
    if (other == r.robot) continue;
    const auto logged = tick.heartbeat_bytes.find(other);
    if (logged != tick.heartbeat_bytes.end()) {
      r.bus->PublishRaw(messages::RobotChannel(other, messages::kHeartbeat), logged->second.data(),
                        logged->second.size());
    } else {
      r.bus->Publish(messages::RobotChannel(other, messages::kHeartbeat), StandInHeartbeat(other, tick));
    }
  }
}

}  // namespace

ReplayResult ReplayRun(const LoggedRun& log, const config::ScenarioConfig& scenario, const ReplayOptions& options) {
  std::vector<int> robots = options.robots;
  if (robots.empty()) {
    for (const config::RobotConfig& r : scenario.robots) robots.push_back(r.id);
  }
  std::sort(robots.begin(), robots.end());
  robots.erase(std::unique(robots.begin(), robots.end()), robots.end());
  const int robot_count = static_cast<int>(scenario.robots.size());

  ReplayResult result;
  CollectedOutputs store;
  agents::WallClock wall_clock;
  std::vector<std::unique_ptr<ReplayedRobot>> replayed;
  for (int robot : robots) {
    scenario.RobotOrThrow(robot);
    auto r = std::make_unique<ReplayedRobot>();
    r->robot = robot;
    r->bus = std::make_unique<agents::Bus>("memq://");
    r->bus->DriveClock(&r->clock);
    r->collector = std::make_unique<OutputCollector>(*r->bus, r->clock, robot, robot == 1, &store);
    r->node = std::make_unique<nodes::RobotNode>(*r->bus, r->clock, wall_clock, scenario, robot);
    r->relayed_shape = scenario.formations.initial;
    result.scope.ticks[robot];  // in scope even if no frame of it is logged
    replayed.push_back(std::move(r));
  }
  result.scope.team = std::binary_search(robots.begin(), robots.end(), 1);

  for (auto& r : replayed) {
    r->bus->Start();
    r->collector->Start();
    r->node->Start();
  }
  LogEventReader frames(log.path);
  LogEvent frame;
  omniform_msgs::frame_t decoded;  // lossy logs: the frame's JPEG checked
  const auto started = SteadyClock::now();
  const int64_t total = static_cast<int64_t>(log.ticks.size());
  for (const LoggedTick& tick : log.ticks) {
    if (options.max_ticks > 0 && result.ticks_replayed >= options.max_ticks) break;
    if (!tick.closed && !tick.image_offsets.empty()) {
      result.first_open_tick = tick.tick;  // the log ends inside this tick: its answers are not all logged
      break;
    }
    std::vector<Awaited> awaited;
    for (auto& r : replayed) {
      agents::Bus& bus = *r->bus;
      bus.PublishRaw(messages::kSimClockChannel, tick.clock_bytes.data(), tick.clock_bytes.size());
      // The other robots' logged detections: robot 1's team localizer uses
      // them all, a follower's leader observer its leaders' (the relative
      // heading from their bearings of it, leader_observer.h).
      for (const auto& [other, bytes] : tick.detections_bytes) {
        if (other == r->robot || other < 1 || other > robot_count) continue;
        bus.PublishRaw(messages::RobotChannel(other, messages::kDetections), bytes.data(), bytes.size());
      }
      PublishHeartbeats(*r, tick, robot_count);
      const auto image = tick.image_offsets.find(r->robot);
      if (image == tick.image_offsets.end()) continue;
      if (r->robot != 1) {
        const auto in_force = log.formation_in_force.find({r->robot, tick.tick});
        if (in_force != log.formation_in_force.end()) {
          const LoggedFormation& formation = log.formations[in_force->second];
          if (formation.message.shape != r->relayed_shape) {
            bus.PublishRaw(messages::kTeamFormationChannel, formation.bytes.data(), formation.bytes.size());
            r->relayed_shape = formation.message.shape;
            ++result.formations_relayed;
          }
        }
      }
      if (!frames.ReadAt(image->second, &frame)) {
        ++result.frames_unreadable;
        continue;
      }
      bus.PublishRaw(frame.channel, frame.data.data(), frame.data.size());
      ++result.frames_fed;
      result.scope.ticks[r->robot].insert(tick.tick);
      // Checked while the robot works on it.
      if (log.frames_lossy && UndecodableJpeg(frame.data, &decoded)) {
        result.undecodable_frames[r->robot].push_back(tick.tick);
      }
      // Another robot's detections of this tick that the log lacks: the
      // answer may wait for the next tick's inputs (run_replayer.h).
      bool inputs_complete = true;
      for (int other : log.robots) {
        if (other != r->robot && other <= robot_count && tick.detections_bytes.count(other) == 0) {
          inputs_complete = false;
        }
      }
      if (!inputs_complete) result.inputs_missing[r->robot].push_back(tick.tick);
      if (r->unanswered < kUnansweredBeforeUnresponsive) awaited.push_back({r.get(), inputs_complete});
    }
    // Every awaited answer of this tick, or the timeout.
    const auto answered = [&](const Awaited& a) {
      const auto outputs = store.outputs.robots.find(a.robot->robot);
      if (outputs == store.outputs.robots.end()) return false;
      return a.command ? outputs->second.commands.count(tick.tick) != 0
                       : outputs->second.detections.count(tick.tick) != 0;
    };
    {
      // The heartbeats go again every kHeartbeatRelayS while a tick is worked
      // on, so that a slow tick (a sanitizer build) does not lose a leader.
      const auto deadline = SteadyClock::now() + Seconds(options.answer_timeout_s);
      std::unique_lock lock(store.mutex);
      const auto all_answered = [&] { return std::all_of(awaited.begin(), awaited.end(), answered); };
      while (!store.changed.wait_until(lock, std::min(deadline, SteadyClock::now() + Seconds(kHeartbeatRelayS)),
                                       all_answered) &&
             SteadyClock::now() < deadline) {
        lock.unlock();
        for (auto& r : replayed) PublishHeartbeats(*r, tick, robot_count);
        lock.lock();
      }
      for (const Awaited& a : awaited) {
        if (answered(a)) continue;
        result.unanswered[a.robot->robot].push_back(tick.tick);
        if (++a.robot->unanswered == kUnansweredBeforeUnresponsive) {
          result.unresponsive_from[a.robot->robot] = tick.tick + 1;
        }
      }
    }
    ++result.ticks_replayed;
    if (options.progress) options.progress(result.ticks_replayed, total);
  }
  // Producers first; then a marker behind everything they published.
  for (auto& r : replayed) r->node->Stop();
  for (auto& r : replayed) r->bus->PublishRaw(kDrainChannel, "\n", 1);
  {
    std::unique_lock lock(store.mutex);
    store.changed.wait_for(lock, Seconds(kDrainTimeoutS),
                           [&] { return store.drained.size() == replayed.size(); });
  }
  for (auto& r : replayed) {
    result.handler_errors += r->node->HandlerErrors();
    r->collector->Stop();
    r->bus->Stop();
  }
  result.wall_seconds = std::chrono::duration<double>(SteadyClock::now() - started).count();
  std::lock_guard lock(store.mutex);
  result.outputs = std::move(store.outputs);
  return result;
}

}  // namespace omniform::replay
