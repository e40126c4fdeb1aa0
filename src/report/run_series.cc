#include "omniform/report/run_series.h"

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <utility>

#include "omniform/controllers/relative_state.h"
#include "time_lookup.h"

namespace omniform::report {

namespace {

using omniform_msgs::leader_estimate_t;
using omniform_msgs::pose_truth_t;
using RobotPair = std::pair<int, int>;  // (follower, leader)

constexpr int64_t kMaxAgeUs = static_cast<int64_t>(kMaxSampleAge * 1e6);
constexpr int64_t kHoldForever = -1;

template <typename Message>
void WidenSpan(const std::vector<Message>& messages, int64_t* first, int64_t* last) {
  for (const Message& m : messages) {
    *first = std::min(*first, m.utime);
    *last = std::max(*last, m.utime);
  }
}

controllers::Pose PoseOf(const pose_truth_t& truth) { return {truth.x, truth.y, truth.theta}; }

bool Usable(const leader_estimate_t& estimate) {
  return estimate.status == leader_estimate_t::STATUS_TRACKING ||
         estimate.status == leader_estimate_t::STATUS_PREDICTING;
}

/// Everything BuildRunSeries looks up, grouped and sorted once.
struct Index {
  std::map<int, std::vector<const pose_truth_t*>> truths;
  std::map<int, std::vector<const omniform_msgs::command_t*>> commands;
  std::map<int, std::vector<const omniform_msgs::mode_t*>> modes;
  std::map<RobotPair, std::vector<const leader_estimate_t*>> estimates;
  std::vector<const omniform_msgs::formation_t*> formations;
  std::vector<const omniform_msgs::team_pose_t*> team_poses;
};

Index MakeIndex(const RunLog& log) {
  Index index;
  index.truths = GroupByTime<int>(log.truths, [](const pose_truth_t& m) { return static_cast<int>(m.robot); });
  index.commands = GroupByTime<int>(log.commands, [](const auto& m) { return static_cast<int>(m.robot); });
  index.modes = GroupByTime<int>(log.modes, [](const auto& m) { return static_cast<int>(m.robot); });
  index.estimates = GroupByTime<RobotPair>(log.estimates, [](const leader_estimate_t& m) {
    return RobotPair{m.robot, m.leader};
  });
  index.formations = GroupByTime<int>(log.formations, [](const auto&) { return 0; })[0];
  index.team_poses = GroupByTime<int>(log.team_poses, [](const auto&) { return 0; })[0];
  return index;
}

std::vector<int> LeadersOf(int robot, const RunLog& log) {
  std::set<int> leaders;
  for (const auto& formation : log.formations) {
    for (const auto& edge : formation.edges) {
      if (edge.to_robot == robot && edge.from_robot != robot) leaders.insert(edge.from_robot);
    }
  }
  for (const auto& estimate : log.estimates) {
    if (estimate.robot == robot && estimate.leader != robot) leaders.insert(estimate.leader);
  }
  return {leaders.begin(), leaders.end()};
}

LeaderSample SampleLeader(const Index& index, const pose_truth_t& follower, int leader,
                          const omniform_msgs::formation_t* formation, double d) {
  LeaderSample sample;
  const int robot = follower.robot;
  if (const pose_truth_t* truth = LatestIn(index.truths, leader, follower.utime, kMaxAgeUs)) {
    const auto state = controllers::SeparationBearingFromPoses(PoseOf(*truth), PoseOf(follower), d);
    sample.separation = state.separation;
    sample.bearing = state.bearing;
  }
  const leader_estimate_t* estimate = LatestIn(index.estimates, RobotPair{robot, leader}, follower.utime, kMaxAgeUs);
  if (estimate != nullptr && Usable(*estimate) && std::isfinite(estimate->rho) && std::isfinite(estimate->beta) &&
      std::isfinite(estimate->relative_heading)) {
    const auto state = controllers::SeparationBearingFromFollowerView(estimate->rho, estimate->beta,
                                                                      estimate->relative_heading, d);
    sample.separation_estimate = state.separation;
    sample.bearing_estimate = state.bearing;
  }
  if (formation != nullptr) {
    for (const auto& edge : formation->edges) {
      if (edge.from_robot == leader && edge.to_robot == robot) {
        sample.separation_desired = edge.desired_l;
        sample.bearing_desired = controllers::WrapAngle(edge.desired_psi);
        sample.controller = edge.controller;
      }
    }
  }
  return sample;
}

void FillModes(const std::vector<const omniform_msgs::mode_t*>& modes, int64_t start, double duration,
               RobotSeries* series) {
  series->has_modes = !modes.empty();
  for (const auto* m : modes) {
    const double t = static_cast<double>(m->utime - start) * 1e-6;
    if (!series->modes.empty() && series->modes.back().mode == m->mode) continue;
    if (!series->modes.empty()) {
      series->modes.back().end = t;
      ++series->mode_switches;
    }
    series->modes.push_back({m->mode, t, duration});
  }
}

RobotSeries BuildRobot(const Index& index, const RunLog& log, int robot, int64_t start, double duration, double d) {
  RobotSeries series;
  series.id = robot;
  series.leaders = LeadersOf(robot, log);
  for (const pose_truth_t* truth : index.truths.at(robot)) {
    RobotRow row;
    row.t = static_cast<double>(truth->utime - start) * 1e-6;
    row.pose = PoseOf(*truth);
    row.v = truth->v;
    row.omega = truth->omega;
    if (const auto* command = LatestIn(index.commands, robot, truth->utime, kMaxAgeUs)) {
      row.v_command = command->v;
      row.omega_command = command->omega;
    }
    if (const auto* mode = LatestIn(index.modes, robot, truth->utime, kHoldForever)) row.mode = mode->mode;
    const auto* formation = LatestAtOrBefore(index.formations, truth->utime, kHoldForever);
    for (const int leader : series.leaders) row.leaders.push_back(SampleLeader(index, *truth, leader, formation, d));
    series.rows.push_back(std::move(row));
  }
  const auto modes = index.modes.find(robot);
  if (modes != index.modes.end()) FillModes(modes->second, start, duration, &series);
  return series;
}

std::vector<LeaderVelocitySeries> BuildLeaderVelocity(const Index& index, int64_t start) {
  std::vector<LeaderVelocitySeries> all;
  for (const auto& [pair, estimates] : index.estimates) {
    LeaderVelocitySeries series{pair.first, pair.second, {}};
    for (const leader_estimate_t* estimate : estimates) {
      if (!Usable(*estimate) || !std::isfinite(estimate->leader_v) || !std::isfinite(estimate->leader_omega)) continue;
      const pose_truth_t* truth = LatestIn(index.truths, pair.second, estimate->utime, kMaxAgeUs);
      if (truth == nullptr) continue;
      series.samples.push_back({static_cast<double>(estimate->utime - start) * 1e-6, truth->v, truth->omega,
                                estimate->leader_v, estimate->leader_omega});
    }
    if (!series.samples.empty()) all.push_back(std::move(series));
  }
  return all;
}

std::vector<LocalizerSample> BuildLocalizer(const Index& index, int64_t start, double duration) {
  std::vector<LocalizerSample> samples;
  for (const auto* pose : index.team_poses) {
    LocalizerSample sample;
    sample.t = static_cast<double>(pose->utime - start) * 1e-6;
    sample.mode = pose->mode;
    double error_sum = 0.0;
    int pairs = 0;
    for (size_t a = 0; a < pose->poses.size(); ++a) {
      for (size_t b = a + 1; b < pose->poses.size(); ++b) {
        const auto& pa = pose->poses[a];
        const auto& pb = pose->poses[b];
        if (!pa.valid || !pb.valid) continue;
        const auto* ta = LatestIn(index.truths, static_cast<int>(pa.robot), pose->utime, kMaxAgeUs);
        const auto* tb = LatestIn(index.truths, static_cast<int>(pb.robot), pose->utime, kMaxAgeUs);
        if (ta == nullptr || tb == nullptr) continue;
        const double truth_range = std::hypot(ta->x - tb->x, ta->y - tb->y);
        const double estimated_range = std::hypot(pa.x - pb.x, pa.y - pb.y);
        if (!(truth_range > 1e-6) || !std::isfinite(estimated_range)) continue;
        error_sum += std::abs(estimated_range - truth_range) / truth_range;
        ++pairs;
      }
    }
    if (pairs > 0) sample.range_error_fraction = error_sum / pairs;
    samples.push_back(sample);
  }
  for (size_t k = 0; k < samples.size(); ++k) {
    const double next = k + 1 < samples.size() ? samples[k + 1].t : duration;
    samples[k].duration = std::clamp(next - samples[k].t, 0.0, kMaxSampleAge);
  }
  return samples;
}

}  // namespace

RunSeries BuildRunSeries(const RunLog& log, double d) {
  if (!(d > 0.0) || !std::isfinite(d)) {
    throw std::invalid_argument("BuildRunSeries: d must be > 0 m, got " + std::to_string(d));
  }
  RunSeries series;
  int64_t first = std::numeric_limits<int64_t>::max();
  int64_t last = std::numeric_limits<int64_t>::min();
  WidenSpan(log.truths, &first, &last);
  WidenSpan(log.commands, &first, &last);
  WidenSpan(log.modes, &first, &last);
  WidenSpan(log.estimates, &first, &last);
  WidenSpan(log.formations, &first, &last);
  WidenSpan(log.team_poses, &first, &last);
  WidenSpan(log.clocks, &first, &last);
  WidenSpan(log.frames, &first, &last);
  WidenSpan(log.detections, &first, &last);
  if (first > last) return series;  // nothing timed in the log
  series.start_utime = first;
  series.duration = static_cast<double>(last - first) * 1e-6;
  if (!log.clocks.empty()) {
    const auto clocks = SortedByTime(GroupByTime<int>(log.clocks, [](const auto&) { return 0; })[0]);
    if (std::isfinite(clocks.back()->real_time_factor)) series.real_time_factor = clocks.back()->real_time_factor;
  }
  const Index index = MakeIndex(log);
  for (const auto& [robot, truths] : index.truths) {
    series.robots.push_back(BuildRobot(index, log, robot, first, series.duration, d));
  }
  series.leader_velocity = BuildLeaderVelocity(index, first);
  series.localizer = BuildLocalizer(index, first, series.duration);
  return series;
}

const RobotSeries* FindRobot(const RunSeries& series, int id) {
  for (const RobotSeries& robot : series.robots) {
    if (robot.id == id) return &robot;
  }
  return nullptr;
}

}  // namespace omniform::report
