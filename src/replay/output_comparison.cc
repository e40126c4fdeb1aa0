#include "omniform/replay/output_comparison.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <functional>

namespace omniform::replay {

namespace {

std::string Number(double value) {
  char text[40];
  std::snprintf(text, sizeof(text), "%.17g", value);
  return text;
}

/// Compares fields one by one and keeps the first that differs.
class Fields {
 public:
  void Double(const std::string& name, double logged, double replayed) {
    uint64_t a = 0, b = 0;
    std::memcpy(&a, &logged, sizeof(a));
    std::memcpy(&b, &replayed, sizeof(b));
    if (a != b) Differ(name, Number(logged), Number(replayed));
  }
  void Int(const std::string& name, int64_t logged, int64_t replayed) {
    if (logged != replayed) Differ(name, std::to_string(logged), std::to_string(replayed));
  }
  void String(const std::string& name, const std::string& logged, const std::string& replayed) {
    if (logged != replayed) Differ(name, "\"" + logged + "\"", "\"" + replayed + "\"");
  }
  bool same() const { return detail_.empty(); }
  const std::string& detail() const { return detail_; }

 private:
  void Differ(const std::string& name, const std::string& logged, const std::string& replayed) {
    if (detail_.empty()) detail_ = name + " " + logged + " (log) vs " + replayed + " (replay)";
  }
  std::string detail_;
};

void CompareCommand(const omniform_msgs::command_t& a, const omniform_msgs::command_t& b, Fields* f) {
  f->Double("v", a.v, b.v);
  f->Double("omega", a.omega, b.omega);
  f->Int("saturated", a.saturated, b.saturated);
}

void CompareMode(const omniform_msgs::mode_t& a, const omniform_msgs::mode_t& b, Fields* f) {
  f->String("mode", a.mode, b.mode);
  f->String("previous", a.previous, b.previous);
  f->String("guard", a.guard, b.guard);
  f->Int("lyapunov_valid", a.lyapunov_valid, b.lyapunov_valid);
  f->Double("lyapunov", a.lyapunov, b.lyapunov);
}

void CompareDetections(const omniform_msgs::detections_t& a, const omniform_msgs::detections_t& b, Fields* f) {
  f->Int("frame_rejected", a.frame_rejected, b.frame_rejected);
  f->Int("num_detections", a.num_detections, b.num_detections);
  for (size_t i = 0; i < a.detections.size() && i < b.detections.size() && f->same(); ++i) {
    const omniform_msgs::detection_t& x = a.detections[i];
    const omniform_msgs::detection_t& y = b.detections[i];
    const std::string at = "detections[" + std::to_string(i) + "].";
    f->Int(at + "teammate", x.teammate, y.teammate);
    f->Int(at + "color", x.color, y.color);
    f->Double(at + "bearing", x.bearing, y.bearing);
    f->Double(at + "range", x.range, y.range);
    f->Double(at + "bearing_sigma", x.bearing_sigma, y.bearing_sigma);
    f->Double(at + "range_sigma", x.range_sigma, y.range_sigma);
    f->Double(at + "centroid_u", static_cast<double>(x.centroid_u), static_cast<double>(y.centroid_u));
    f->Double(at + "centroid_v", static_cast<double>(x.centroid_v), static_cast<double>(y.centroid_v));
    f->Int(at + "area", x.area, y.area);
    f->Double(at + "quality", static_cast<double>(x.quality), static_cast<double>(y.quality));
  }
}

void CompareObstacle(const omniform_msgs::obstacle_t& a, const omniform_msgs::obstacle_t& b, Fields* f) {
  f->Int("valid", a.valid, b.valid);
  f->Double("nearest_x", a.nearest_x, b.nearest_x);
  f->Double("nearest_y", a.nearest_y, b.nearest_y);
  f->Double("distance", a.distance, b.distance);
  f->Double("direction", a.direction, b.direction);
  f->Int("collision", a.collision, b.collision);
}

void CompareEstimate(const omniform_msgs::leader_estimate_t& a, const omniform_msgs::leader_estimate_t& b,
                     Fields* f) {
  f->Int("status", a.status, b.status);
  f->Double("rho", a.rho, b.rho);
  f->Double("beta", a.beta, b.beta);
  f->Double("relative_heading", a.relative_heading, b.relative_heading);
  f->Double("leader_v", a.leader_v, b.leader_v);
  f->Double("leader_omega", a.leader_omega, b.leader_omega);
  f->Double("seconds_since_measurement", a.seconds_since_measurement, b.seconds_since_measurement);
  f->Int("state_size", a.state_size, b.state_size);
  for (size_t i = 0; i < a.state.size() && i < b.state.size(); ++i) {
    f->Double("state[" + std::to_string(i) + "]", a.state[i], b.state[i]);
  }
  for (size_t r = 0; r < a.covariance.size() && r < b.covariance.size(); ++r) {
    for (size_t c = 0; c < a.covariance[r].size() && c < b.covariance[r].size(); ++c) {
      f->Double("covariance[" + std::to_string(r) + "][" + std::to_string(c) + "]", a.covariance[r][c],
                b.covariance[r][c]);
    }
  }
}

void CompareFormation(const omniform_msgs::formation_t& a, const omniform_msgs::formation_t& b, Fields* f) {
  f->String("shape", a.shape, b.shape);
  f->Int("tick", a.tick, b.tick);
  f->Double("scale", a.scale, b.scale);
  f->Int("num_edges", a.num_edges, b.num_edges);
  for (size_t i = 0; i < a.edges.size() && i < b.edges.size(); ++i) {
    const std::string at = "edges[" + std::to_string(i) + "].";
    f->Int(at + "from_robot", a.edges[i].from_robot, b.edges[i].from_robot);
    f->Int(at + "to_robot", a.edges[i].to_robot, b.edges[i].to_robot);
    f->Int(at + "controller", a.edges[i].controller, b.edges[i].controller);
    f->Double(at + "desired_l", a.edges[i].desired_l, b.edges[i].desired_l);
    f->Double(at + "desired_psi", a.edges[i].desired_psi, b.edges[i].desired_psi);
  }
}

void CompareTeamPose(const omniform_msgs::team_pose_t& a, const omniform_msgs::team_pose_t& b, Fields* f) {
  f->Int("mode", a.mode, b.mode);
  f->Double("scale", a.scale, b.scale);
  f->Int("num_robots", a.num_robots, b.num_robots);
  for (size_t i = 0; i < a.poses.size() && i < b.poses.size(); ++i) {
    const std::string at = "poses[" + std::to_string(i) + "].";
    f->Int(at + "valid", a.poses[i].valid, b.poses[i].valid);
    f->Double(at + "x", a.poses[i].x, b.poses[i].x);
    f->Double(at + "y", a.poses[i].y, b.poses[i].y);
    f->Double(at + "theta", a.poses[i].theta, b.poses[i].theta);
    f->Double(at + "sigma_xy", a.poses[i].sigma_xy, b.poses[i].sigma_xy);
  }
  f->String("visible", "", a.visible == b.visible ? "" : "another visibility matrix");
}

/// Walks the union of both maps' keys in scope, in key order.
template <typename Key, typename Message>
void CompareKeyed(const std::map<Key, Message>& logged, const std::map<Key, Message>& replayed,
                  const std::function<bool(const Key&)>& in_scope, const std::function<int64_t(const Key&)>& tick_of,
                  const std::function<void(const Message&, const Message&, Fields*)>& compare, ChannelDiff* diff) {
  auto a = logged.begin();
  auto b = replayed.begin();
  const auto note = [&](const Key& key, const std::string& detail) {
    ++diff->differing;
    if (diff->first_tick < 0) {
      diff->first_tick = tick_of(key);
      diff->first_detail = detail;
    }
  };
  while (a != logged.end() || b != replayed.end()) {
    const bool take_a = b == replayed.end() || (a != logged.end() && a->first < b->first);
    const bool take_b = a == logged.end() || (b != replayed.end() && b->first < a->first);
    if (take_a) {
      if (in_scope(a->first)) {
        ++diff->compared;
        note(a->first, "missing in the replay");
      }
      ++a;
    } else if (take_b) {
      if (in_scope(b->first)) {
        ++diff->compared;
        note(b->first, "not in the log");
      }
      ++b;
    } else {
      if (in_scope(a->first)) {
        ++diff->compared;
        Fields fields;
        compare(a->second, b->second, &fields);
        if (!fields.same()) note(a->first, fields.detail());
      }
      ++a;
      ++b;
    }
  }
}

template <typename Message>
ChannelDiff ByTick(int robot, const std::string& channel, const std::map<int64_t, Message>& logged,
                   const std::map<int64_t, Message>& replayed, const std::set<int64_t>& ticks,
                   void (*compare)(const Message&, const Message&, Fields*)) {
  ChannelDiff diff;
  diff.robot = robot;
  diff.channel = channel;
  CompareKeyed<int64_t, Message>(
      logged, replayed, [&](const int64_t& tick) { return ticks.count(tick) != 0; },
      [](const int64_t& tick) { return tick; }, compare, &diff);
  return diff;
}

const RobotOutputs& OutputsOf(const RunOutputs& outputs, int robot) {
  static const RobotOutputs kNone;
  const auto it = outputs.robots.find(robot);
  return it == outputs.robots.end() ? kNone : it->second;
}

}  // namespace

std::vector<ChannelDiff> CompareOutputs(const RunOutputs& logged, const RunOutputs& replayed,
                                        const ComparisonScope& scope) {
  std::vector<ChannelDiff> diffs;
  for (const auto& entry : scope.ticks) {
    const int robot = entry.first;
    const std::set<int64_t>& ticks = entry.second;
    const RobotOutputs& a = OutputsOf(logged, robot);
    const RobotOutputs& b = OutputsOf(replayed, robot);
    const auto channel = [robot](const char* suffix) { return messages::RobotChannel(robot, suffix); };
    diffs.push_back(ByTick(robot, channel(messages::kCommand), a.commands, b.commands, ticks, &CompareCommand));
    diffs.push_back(ByTick(robot, channel(messages::kMode), a.modes, b.modes, ticks, &CompareMode));
    diffs.push_back(
        ByTick(robot, channel(messages::kDetections), a.detections, b.detections, ticks, &CompareDetections));
    diffs.push_back(ByTick(robot, channel(messages::kObstacle), a.obstacles, b.obstacles, ticks, &CompareObstacle));
    ChannelDiff estimates;
    estimates.robot = robot;
    estimates.channel = channel(messages::kLeaderEstimate);
    using EstimateKey = std::pair<int64_t, int>;
    CompareKeyed<EstimateKey, omniform_msgs::leader_estimate_t>(
        a.estimates, b.estimates, [&](const EstimateKey& key) { return ticks.count(key.first) != 0; },
        [](const EstimateKey& key) { return key.first; }, &CompareEstimate, &estimates);
    diffs.push_back(estimates);
  }
  const auto robot1 = scope.ticks.find(1);
  if (scope.team && robot1 != scope.ticks.end() && !robot1->second.empty()) {
    const std::set<int64_t>& ticks = robot1->second;
    const int64_t last = *ticks.rbegin();
    ChannelDiff formations;
    formations.channel = messages::kTeamFormationChannel;
    // A change is in scope when either side made it by the last replayed tick.
    const auto tick_of = [&](const int32_t& seq) {
      const auto in_log = logged.formations.find(seq);
      const auto in_replay = replayed.formations.find(seq);
      int64_t tick = INT64_MAX;
      if (in_log != logged.formations.end()) tick = std::min(tick, in_log->second.tick);
      if (in_replay != replayed.formations.end()) tick = std::min(tick, in_replay->second.tick);
      return tick;
    };
    CompareKeyed<int32_t, omniform_msgs::formation_t>(
        logged.formations, replayed.formations, [&](const int32_t& seq) { return tick_of(seq) <= last; },
        tick_of, &CompareFormation, &formations);
    diffs.push_back(formations);
    diffs.push_back(ByTick(0, messages::kTeamPoseChannel, logged.team_poses, replayed.team_poses, ticks,
                           &CompareTeamPose));
  }
  return diffs;
}

bool Identical(const std::vector<ChannelDiff>& diffs) {
  for (const ChannelDiff& d : diffs) {
    if (d.differing != 0) return false;
  }
  return true;
}

}  // namespace omniform::replay
