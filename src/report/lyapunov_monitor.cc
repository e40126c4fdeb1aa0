#include "omniform/report/lyapunov_monitor.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "omniform/controllers/lyapunov_functions.h"
#include "omniform/report/run_metrics.h"

namespace omniform::report {

namespace {

// [s] round-off of a row's time: utimes are whole µs.
constexpr double kTimeTolerance = 1e-7;
// Two desired values closer than this are the same function's.
constexpr double kSameDesired = 1e-9;

int64_t Micros(double t) { return std::llround(t * 1e6); }

/// The edges in force at a row: (leader, l^d, ψ^d), ascending leader.
struct Edge {
  int leader = 0;
  double separation = 0.0;
  double bearing = 0.0;
};

std::vector<Edge> EdgesInForce(const RobotSeries& robot, const RobotRow& row) {
  std::vector<Edge> edges;
  for (size_t k = 0; k < row.leaders.size() && k < robot.leaders.size(); ++k) {
    const LeaderSample& s = row.leaders[k];
    if (!s.separation_desired || !(*s.separation_desired > 0)) continue;
    edges.push_back({robot.leaders[k], *s.separation_desired, s.bearing_desired.value_or(0.0)});
  }
  return edges;
}

bool SameFunction(const std::vector<Edge>& a, const std::vector<Edge>& b) {
  if (a.size() != b.size()) return false;
  for (size_t k = 0; k < a.size(); ++k) {
    if (a[k].leader != b[k].leader || std::abs(a[k].separation - b[k].separation) > kSameDesired ||
        std::abs(controllers::WrapAngle(a[k].bearing - b[k].bearing)) > kSameDesired) {
      return false;
    }
  }
  return true;
}

/// Each robot's truth heading by the µs of its rows.
using HeadingIndex = std::map<int, std::map<int64_t, double>>;

HeadingIndex IndexHeadings(const RunSeries& series) {
  HeadingIndex index;
  for (const RobotSeries& robot : series.robots) {
    auto& headings = index[robot.id];
    for (const RobotRow& row : robot.rows) headings[Micros(row.t)] = row.pose.theta;
  }
  return index;
}

std::optional<double> HeadingAt(const HeadingIndex& index, int robot, double t) {
  const auto of_robot = index.find(robot);
  if (of_robot == index.end()) return std::nullopt;
  const auto at = of_robot->second.find(Micros(t));
  if (at == of_robot->second.end()) return std::nullopt;
  return at->second;
}

LyapunovSample SampleOf(const RobotSeries& robot, const RobotRow& row, const HeadingIndex& headings) {
  LyapunovSample sample;
  sample.t = row.t;
  struct InForce {
    const LeaderSample* sample;
    int leader;
  };
  std::vector<InForce> in_force;
  for (size_t k = 0; k < row.leaders.size() && k < robot.leaders.size(); ++k) {
    const LeaderSample& s = row.leaders[k];
    if (s.separation_desired && *s.separation_desired > 0) in_force.push_back({&s, robot.leaders[k]});
  }
  if (in_force.empty() || in_force.size() > 2) return sample;
  std::vector<controllers::SeparationBearingState> states;
  for (const InForce& edge : in_force) {
    const std::optional<double> leader_heading = HeadingAt(headings, edge.leader, row.t);
    if (!edge.sample->separation || !edge.sample->bearing || !leader_heading) return sample;
    states.push_back({*edge.sample->separation, *edge.sample->bearing,
                      controllers::WrapAngle(*leader_heading - row.pose.theta)});
  }
  if (in_force.size() == 1) {
    const LeaderSample& s = *in_force.front().sample;
    if (!s.bearing_desired) return sample;
    sample.v = controllers::LeaderFollowerLyapunov(states.front(), {*s.separation_desired, *s.bearing_desired});
    sample.function = "eq. 8";
    return sample;
  }
  // V3 of eq. 23 with leader a as R1 and b as R2 (edge13, edge23); edge12 is V12's, unused here.
  controllers::TriangleState triangle;
  triangle.edge13 = states[0];
  triangle.edge23 = states[1];
  controllers::SeparationSeparationTarget target;
  target.separation13 = *in_force[0].sample->separation_desired;
  target.separation23 = *in_force[1].sample->separation_desired;
  sample.v = controllers::FormationLyapunov(triangle, target).v3;
  sample.function = "eq. 23";
  return sample;
}

std::vector<ObstacleEncounter> EncountersOf(const RobotSeries& robot) {
  std::vector<ObstacleEncounter> encounters;
  for (const ModeInterval& interval : robot.modes) {
    if (!IsObstacleAvoidanceMode(interval.mode)) continue;
    if (!encounters.empty() && interval.start - encounters.back().end < kObstacleEncounterGap) {
      encounters.back().end = interval.end;
    } else {
      encounters.push_back({interval.start, interval.end, 0});
    }
  }
  return encounters;
}

void JudgeSwitch(const RobotSeries& robot, const std::vector<LyapunovSample>& samples, LyapunovSwitch* s) {
  // The last row before the switch and the rows of its window.
  const auto first_after = std::lower_bound(robot.rows.begin(), robot.rows.end(), s->t - kTimeTolerance,
                                            [](const RobotRow& row, double t) { return row.t < t; });
  if (first_after == robot.rows.begin() || first_after == robot.rows.end()) return;
  const size_t before = static_cast<size_t>(first_after - robot.rows.begin()) - 1;
  if (robot.rows.back().t < s->t + kLyapunovRiseWindow - kTimeTolerance) return;  // the run ends first
  s->v_before = samples[before].v;
  // The function must be the same from kFormationChangeGrace before the
  // switch to the end of its window: a follower's switch follows the
  // TEAM.FORMATION that causes it by a tick or more.
  size_t first = before;
  while (first > 0 && robot.rows[first - 1].t >= s->t - kFormationChangeGrace - kTimeTolerance) --first;
  const std::vector<Edge> function = EdgesInForce(robot, robot.rows[first]);
  bool same_function = true, complete = s->v_before.has_value();
  for (size_t k = first + 1; k < robot.rows.size() && robot.rows[k].t <= s->t + kLyapunovRiseWindow + kTimeTolerance;
       ++k) {
    same_function = same_function && SameFunction(function, EdgesInForce(robot, robot.rows[k]));
    if (k <= before) continue;
    if (!samples[k].v) {
      complete = false;
      continue;
    }
    s->v_after = std::max(s->v_after.value_or(*samples[k].v), *samples[k].v);
  }
  if (!same_function) {
    s->at_formation_change = true;
    return;
  }
  // AutonNavig and CollisionRecovery have no leader to converge to: the
  // argument of §IV-B covers the formation modes and SD_oC, not them.
  if (!complete || !s->v_after || IsRecoveryMode(s->from) || IsRecoveryMode(s->to)) return;
  s->judged = true;
  const double tolerance = std::max(kLyapunovRiseFloor, kLyapunovRiseRelative * *s->v_before);
  s->rose = *s->v_after > *s->v_before + tolerance;
}

}  // namespace

std::vector<LyapunovSample> LyapunovSamples(const RunSeries& series, const RobotSeries& robot) {
  const HeadingIndex headings = IndexHeadings(series);
  std::vector<LyapunovSample> samples;
  samples.reserve(robot.rows.size());
  for (const RobotRow& row : robot.rows) samples.push_back(SampleOf(robot, row, headings));
  return samples;
}

std::vector<FollowerLyapunov> MonitorLyapunov(const RunSeries& series) {
  std::vector<FollowerLyapunov> monitors;
  for (const RobotSeries& robot : series.robots) {
    if (robot.leaders.empty() || !robot.has_modes) continue;
    FollowerLyapunov monitor;
    monitor.id = robot.id;
    monitor.samples = LyapunovSamples(series, robot);
    monitor.encounters = EncountersOf(robot);
    for (size_t k = 1; k < robot.modes.size(); ++k) {
      LyapunovSwitch s;
      s.t = robot.modes[k].start;
      s.from = robot.modes[k - 1].mode;
      s.to = robot.modes[k].mode;
      s.in_obstacle_encounter = IsObstacleAvoidanceMode(s.from) || IsObstacleAvoidanceMode(s.to);
      for (ObstacleEncounter& encounter : monitor.encounters) {
        if (s.t >= encounter.start - kObstacleEncounterMargin && s.t <= encounter.end + kObstacleEncounterMargin) {
          s.in_obstacle_encounter = true;
        }
        if (s.t >= encounter.start - kTimeTolerance && s.t <= encounter.end + kTimeTolerance) ++encounter.switches;
      }
      JudgeSwitch(robot, monitor.samples, &s);
      monitor.judged += s.judged ? 1 : 0;
      monitor.at_formation_change += s.at_formation_change ? 1 : 0;
      if (s.judged && !s.in_obstacle_encounter) {
        const double rise = *s.v_after - *s.v_before;
        monitor.largest_rise_outside_obstacles = std::max(monitor.largest_rise_outside_obstacles.value_or(rise), rise);
      }
      if (s.rose) {
        ++monitor.rises;
        ++(s.in_obstacle_encounter ? monitor.rises_in_obstacles : monitor.rises_outside_obstacles);
      }
      monitor.switches.push_back(std::move(s));
    }
    for (const ObstacleEncounter& encounter : monitor.encounters) {
      monitor.encounter_switches_max = std::max(monitor.encounter_switches_max.value_or(0), encounter.switches);
    }
    monitors.push_back(std::move(monitor));
  }
  return monitors;
}

}  // namespace omniform::report
