#include "omniform/replay/logged_run.h"

#include <algorithm>
#include <iterator>
#include <map>
#include <set>

#include "omniform/messages/guarded_decode.h"
#include "omniform/replay/log_event_reader.h"

namespace omniform::replay {

namespace {

template <typename Message>
bool Decode(const LogEvent& event, Message* out) {
  return messages::GuardedDecode(event.data.data(), event.data.size(), out) == messages::DecodeStatus::kOk;
}

/// Builds the index while the log is walked once.
class Indexer {
 public:
  explicit Indexer(LoggedRun* run) : run_(run) {}

  void Take(const LogEvent& event, int64_t index) {
    const std::string& channel = event.channel;
    if (channel == messages::kSimClockChannel) {
      TakeClock(event);
    } else if (channel == messages::kSimRunInfoChannel) {
      omniform_msgs::run_info_t info;
      if (!Decode(event, &info)) {
        Reject(event.channel);
      } else if (!run_->run_info) {
        run_->run_info = std::move(info);
      }
    } else if (channel == messages::kTeamFormationChannel) {
      LoggedFormation formation;
      if (!Decode(event, &formation.message)) {
        Reject(event.channel);
        return;
      }
      formation.event_index = index;
      formation.bytes = event.data;
      run_->formations.push_back(std::move(formation));
      run_->outputs.Take(channel, event.data.data(), event.data.size());
    } else if (channel == messages::kTeamPoseChannel) {
      const int64_t rejected_before = run_->outputs.rejected;
      run_->outputs.Take(channel, event.data.data(), event.data.size());
      if (run_->outputs.rejected != rejected_before) Reject(channel);
    } else {
      TakeOther(event, index);
    }
  }

  void Finish() {
    run_->frames_lossy = run_->jpeg_frames > 0 && run_->run_info &&
                         run_->run_info->frame_format != omniform_msgs::frame_t::FORMAT_JPEG;
    for (size_t i = 0; i + 1 < run_->ticks.size(); ++i) run_->ticks[i].closed = true;
    // The formation in force at each follower's frame k: the last one logged
    // that was decided on a frame before k (FollowerController's rule).
    // By decision tick, the latest formation (in log order) decided on that
    // tick or before: then one search per frame.
    std::map<int64_t, size_t> latest_by_tick;
    for (size_t f = 0; f < run_->formations.size(); ++f) {
      size_t& latest = latest_by_tick[run_->formations[f].message.tick];
      latest = std::max(latest, f);
    }
    size_t running_max = 0;
    for (auto& [tick, latest] : latest_by_tick) {
      running_max = std::max(running_max, latest);
      latest = running_max;
    }
    for (const auto& entry : completion_) {
      const int64_t tick = entry.first.second;
      const auto after = latest_by_tick.lower_bound(tick);  // first decided on tick or later
      if (after == latest_by_tick.begin()) continue;
      run_->formation_in_force[entry.first] = std::prev(after)->second;
    }
    run_->robots.assign(robots_.begin(), robots_.end());
  }

 private:
  void TakeClock(const LogEvent& event) {
    omniform_msgs::sim_clock_t clock;
    if (!Decode(event, &clock)) {
      Reject(event.channel);
      return;
    }
    LoggedTick tick;
    tick.tick = clock.tick;
    tick.utime = clock.utime;
    tick.running = clock.running != 0;
    tick.clock_bytes = event.data;
    if (!tick.running) run_->ended = true;
    tick.heartbeat_bytes = latest_heartbeats_;
    tick_index_[clock.tick] = run_->ticks.size();
    run_->ticks.push_back(std::move(tick));
  }

  void TakeOther(const LogEvent& event, int64_t index) {
    int robot = 0;
    std::string suffix;
    if (!messages::ParseRobotChannel(event.channel, &robot, &suffix)) return;
    if (suffix == messages::kHeartbeat) {
      omniform_msgs::heartbeat_t beat;
      if (!Decode(event, &beat) || beat.robot != robot) {
        Reject(event.channel);
        return;
      }
      latest_heartbeats_[robot] = event.data;
      return;
    }
    if (suffix == messages::kImage) {
      if (!Decode(event, &frame_) || frame_.robot != robot) {
        Reject(event.channel);
        return;
      }
      robots_.insert(robot);
      if (frame_.format == omniform_msgs::frame_t::FORMAT_JPEG) ++run_->jpeg_frames;
      LoggedTick* tick = Tick(frame_.tick);
      if (tick == nullptr || frame_.utime != tick->utime) {
        run_->refused_frames[robot].push_back(frame_.tick);
        return;
      }
      tick->image_offsets.emplace(robot, event.offset);
      return;
    }
    const int64_t rejected_before = run_->outputs.rejected;
    if (!run_->outputs.Take(event.channel, event.data.data(), event.data.size())) return;
    if (run_->outputs.rejected != rejected_before) {
      Reject(event.channel);
      return;
    }
    // The inputs that complete a follower's frame, and what robot 1's
    // localizer reads from the others.
    int64_t tick = -1;
    if (suffix == messages::kDetections) {
      omniform_msgs::detections_t m;
      if (Decode(event, &m)) tick = m.tick;
      if (LoggedTick* logged = Tick(tick)) logged->detections_bytes.emplace(robot, event.data);
    } else if (suffix == messages::kLeaderEstimate) {
      omniform_msgs::leader_estimate_t m;
      if (Decode(event, &m)) tick = m.tick;
    } else if (suffix == messages::kObstacle) {
      omniform_msgs::obstacle_t m;
      if (Decode(event, &m)) tick = m.tick;
    }
    if (tick >= 0) {
      int64_t& completed_at = completion_[{robot, tick}];
      completed_at = std::max(completed_at, index);
    }
  }

  void Reject(const std::string& channel) {
    ++run_->rejected;
    ++run_->rejected_by_channel[channel];
  }

  LoggedTick* Tick(int64_t tick) {
    const auto it = tick_index_.find(tick);
    return it == tick_index_.end() ? nullptr : &run_->ticks[it->second];
  }

  LoggedRun* run_;
  std::map<int64_t, size_t> tick_index_;
  std::map<std::pair<int, int64_t>, int64_t> completion_;
  std::set<int> robots_;
  std::map<int, std::vector<uint8_t>> latest_heartbeats_;
  omniform_msgs::frame_t frame_;  // reused: frames are large
};

}  // namespace

const LoggedTick* LoggedRun::FindTick(int64_t tick) const {
  for (const LoggedTick& t : ticks) {
    if (t.tick == tick) return &t;
  }
  return nullptr;
}

LoggedRun ReadLoggedRun(const std::string& path) {
  LogEventReader reader(path);
  LoggedRun run;
  run.path = path;
  Indexer indexer(&run);
  LogEvent event;
  int64_t index = 0;
  while (reader.Next(&event)) indexer.Take(event, index++);
  indexer.Finish();
  run.events_read = reader.events_read();
  run.problems = reader.problems();
  if (run.events_read == 0) {
    throw LogReadError(path + ": not an LCM log (no readable event" +
                       (run.problems.empty() ? std::string(", the file is empty)") : "; " + run.problems.front() + ")"));
  }
  return run;
}

}  // namespace omniform::replay
