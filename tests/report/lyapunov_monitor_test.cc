#include "omniform/report/lyapunov_monitor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "omniform/controllers/lyapunov_functions.h"
#include "omniform/report/run_metrics.h"

namespace omniform::report {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 0.05;  // one control tick

/// R1 driving along x; R2 behind it with one edge (l^d = 1, ψ^d = π) whose
/// truth separation is 1 + error(t); R2 in `modes` (contiguous, [start, end)).
RunSeries PairSeries(const std::function<double(double)>& error, const std::vector<ModeInterval>& modes,
                     double duration = 20.0, const std::function<double(double)>& desired = [](double) { return 1.0; }) {
  RunSeries series;
  series.duration = duration;
  RobotSeries leader, follower;
  leader.id = 1;
  follower.id = 2;
  follower.leaders = {1};
  follower.modes = modes;
  follower.has_modes = !modes.empty();
  follower.mode_switches = modes.empty() ? 0 : static_cast<int>(modes.size()) - 1;
  for (int k = 0; k * kDt <= duration + 1e-9; ++k) {
    const double t = k * kDt;
    RobotRow lead;
    lead.t = t;
    lead.pose = {0.3 * t, 0.0, 0.0};
    leader.rows.push_back(lead);
    RobotRow row;
    row.t = t;
    row.pose = {0.3 * t - 1.0, 0.0, 0.0};
    LeaderSample s;
    s.separation = desired(t) + error(t);
    s.bearing = kPi;
    s.separation_desired = desired(t);
    s.bearing_desired = kPi;
    row.leaders.push_back(s);
    for (const ModeInterval& m : modes) {
      if (t >= m.start && t < m.end) row.mode = m.mode;
    }
    follower.rows.push_back(row);
  }
  series.robots = {leader, follower};
  return series;
}

FollowerLyapunov Only(const std::vector<FollowerLyapunov>& monitors) {
  EXPECT_EQ(monitors.size(), 1u);
  return monitors.front();
}

// Eq. 8 with P12 = ½ I on one edge: ½ (e_l² + e_ψ² + (θ1 − θ2)²).
TEST(LyapunovMonitor, OneEdgeIsEquationEight) {
  RunSeries series = PairSeries([](double) { return 0.2; }, {{"SB12C", 0.0, 20.0}});
  series.robots[1].rows[10].pose.theta = 0.1;                  // θ1 − θ2 = −0.1
  series.robots[1].rows[10].leaders[0].bearing = kPi - 0.3;    // e_ψ = 0.3
  const std::vector<LyapunovSample> samples = LyapunovSamples(series, series.robots[1]);
  EXPECT_EQ(samples[10].function, "eq. 8");
  EXPECT_NEAR(*samples[10].v, 0.5 * (0.04 + 0.09 + 0.01), 1e-12);
  EXPECT_NEAR(*samples[0].v, 0.5 * 0.04, 1e-12);
}

// Two edges (R3 behind R1 and R2): V3 of eq. 23, ½ (e1² + e4² + e3²), e3 = θ1 − θ3.
TEST(LyapunovMonitor, TwoEdgesAreV3OfEquationTwentyThree) {
  RunSeries series;
  RobotSeries r1, r2, r3;
  r1.id = 1;
  r2.id = 2;
  r3.id = 3;
  r3.leaders = {1, 2};
  const controllers::Pose p1{0, 0, 0.2}, p2{-0.9, 0.5, 0.0}, p3{-0.8, -0.6, -0.1};
  const auto row_at = [](const controllers::Pose& pose) {
    RobotRow row;
    row.pose = pose;
    return row;
  };
  r1.rows = {row_at(p1)};
  r2.rows = {row_at(p2)};
  RobotRow row = row_at(p3);
  const controllers::TriangleState truth = controllers::TriangleStateFromPoses(p1, p2, p3, 0.1);
  LeaderSample to1, to2;
  to1.separation = truth.edge13.separation;
  to1.bearing = truth.edge13.bearing;
  to1.separation_desired = 1.0;
  to2.separation = truth.edge23.separation;
  to2.bearing = truth.edge23.bearing;
  to2.separation_desired = 1.1;
  row.leaders = {to1, to2};
  r3.rows = {row};
  series.robots = {r1, r2, r3};
  const std::vector<LyapunovSample> samples = LyapunovSamples(series, series.robots[2]);
  ASSERT_TRUE(samples[0].v);
  EXPECT_EQ(samples[0].function, "eq. 23");
  const double e1 = 1.0 - truth.edge13.separation, e4 = 1.1 - truth.edge23.separation, e3 = 0.2 - (-0.1);
  EXPECT_NEAR(*samples[0].v, 0.5 * (e1 * e1 + e4 * e4 + e3 * e3), 1e-12);
  controllers::SeparationSeparationTarget target;
  target.separation13 = 1.0;
  target.separation23 = 1.1;
  EXPECT_NEAR(*samples[0].v, controllers::FormationLyapunov(truth, target).v3, 1e-12);
}

// V falls through the switch at 5 s (the new mode keeps converging) and rises
// after the one at 12 s (the error grows from 0.05 m to 0.3 m in 0.5 s).
TEST(LyapunovMonitor, CountsTheSwitchAtWhichVRose) {
  const auto error = [](double t) {
    if (t < 12.0) return 0.5 * std::exp(-0.2 * t);
    return 0.5 * std::exp(-0.2 * 12.0) + 0.5 * (t - 12.0);
  };
  const FollowerLyapunov m =
      Only(MonitorLyapunov(PairSeries(error, {{"SB13C", 0, 5}, {"S13S23C", 5, 12}, {"SB13C", 12, 20}})));
  ASSERT_EQ(m.switches.size(), 2u);
  EXPECT_TRUE(m.switches[0].judged);
  EXPECT_FALSE(m.switches[0].rose);
  EXPECT_LT(*m.switches[0].v_after, *m.switches[0].v_before);
  EXPECT_TRUE(m.switches[1].judged);
  EXPECT_TRUE(m.switches[1].rose);
  EXPECT_EQ(m.judged, 2);
  EXPECT_EQ(m.rises, 1);
  EXPECT_EQ(m.rises_outside_obstacles, 1);
  EXPECT_EQ(m.rises_in_obstacles, 0);
  EXPECT_TRUE(m.encounters.empty());
  EXPECT_FALSE(m.encounter_switches_max);
}

// A wobble below the floor (truth noise the estimates allow) is no rise; the
// same wobble on a large V is within kLyapunovRiseRelative of it.
TEST(LyapunovMonitor, ToleratesWhatTheEstimatesAllow) {
  const auto small = [](double t) { return 0.02 + (t >= 10.0 ? 0.01 * std::sin(8.0 * (t - 10.0)) : 0.0); };
  const FollowerLyapunov quiet = Only(MonitorLyapunov(PairSeries(small, {{"SB13C", 0, 10}, {"S13S23C", 10, 20}})));
  EXPECT_EQ(quiet.judged, 1);
  EXPECT_EQ(quiet.rises, 0);
  const auto large = [](double t) { return 0.6 + (t >= 10.0 ? 0.01 * std::sin(8.0 * (t - 10.0)) : 0.0); };
  EXPECT_EQ(Only(MonitorLyapunov(PairSeries(large, {{"SB13C", 0, 10}, {"S13S23C", 10, 20}}))).rises, 0);
  // A real rise on a large V: 0.6 m to 0.75 m (V from 0.18 to 0.28).
  const auto grows = [](double t) { return 0.6 + (t >= 10.0 ? 0.3 * (t - 10.0) : 0.0); };
  EXPECT_EQ(Only(MonitorLyapunov(PairSeries(grows, {{"SB13C", 0, 10}, {"S13S23C", 10, 20}}))).rises, 1);
}

// SDoC entered at 5 s lets V rise (inside the encounter); the follower leaves
// at 8 s, re-enters at 9 s and leaves at 10 s: one encounter (gap 1 s <
// kObstacleEncounterGap) with 4 switches — chattering. V rises again at a
// switch at 16 s, more than kObstacleEncounterMargin after it: outside.
TEST(LyapunovMonitor, SplitsRisesByObstacleEncounter) {
  const auto error = [](double t) {
    if (t < 5.0) return 0.05;
    if (t < 8.0) return 0.05 + 0.1 * (t - 5.0);  // pushed off by the obstacle
    if (t < 16.0) return 0.35 * std::exp(-(t - 8.0));
    return 0.35 * std::exp(-8.0) + 0.4 * (t - 16.0);
  };
  const std::vector<ModeInterval> modes = {{"SB12C", 0, 5},   {"SD12oC", 5, 8},   {"SB12C", 8, 9},
                                           {"SD12oC", 9, 10}, {"SB12C", 10, 16}, {"AltSB12C", 16, 20}};
  const FollowerLyapunov m = Only(MonitorLyapunov(PairSeries(error, modes)));
  ASSERT_EQ(m.encounters.size(), 1u);
  EXPECT_DOUBLE_EQ(m.encounters[0].start, 5.0);
  EXPECT_DOUBLE_EQ(m.encounters[0].end, 10.0);
  EXPECT_EQ(m.encounters[0].switches, 4);
  EXPECT_EQ(*m.encounter_switches_max, 4);
  ASSERT_EQ(m.switches.size(), 5u);
  EXPECT_TRUE(m.switches[0].rose);  // into SDoC
  for (int k = 0; k < 4; ++k) EXPECT_TRUE(m.switches[k].in_obstacle_encounter) << k;
  EXPECT_FALSE(m.switches[4].in_obstacle_encounter);
  EXPECT_TRUE(m.switches[4].rose);
  EXPECT_GE(m.rises_in_obstacles, 1);
  EXPECT_EQ(m.rises_outside_obstacles, 1);
  EXPECT_EQ(m.rises, m.rises_in_obstacles + m.rises_outside_obstacles);
  ASSERT_TRUE(m.largest_rise_outside_obstacles);
  EXPECT_GT(*m.largest_rise_outside_obstacles, 0.5 * 0.19 * 0.19);
}

// An entry and an exit only: two switches, no chattering.
TEST(LyapunovMonitor, AnEncounterWithoutChatteringHasTwoSwitches) {
  const FollowerLyapunov m = Only(MonitorLyapunov(
      PairSeries([](double) { return 0.05; }, {{"SB12C", 0, 5}, {"SD12oC", 5, 8}, {"SB12C", 8, 20}})));
  EXPECT_EQ(*m.encounter_switches_max, 2);
  EXPECT_EQ(m.rises, 0);
}

// The desired separation changes at 7 s (a formation change) and the
// follower switches a tick later: V is then another formation's function, so
// the switch is not judged, whatever V does.
TEST(LyapunovMonitor, DoesNotJudgeASwitchAtAFormationChange) {
  const auto desired = [](double t) { return t < 7.0 ? 1.0 : 2.0; };
  const auto error = [](double t) { return t < 7.0 ? 0.0 : -1.0 * std::exp(-(t - 7.0)); };
  const FollowerLyapunov m = Only(MonitorLyapunov(
      PairSeries(error, {{"SB12C", 0, 7.05}, {"SB23C", 7.05, 20}}, 20.0, desired)));
  ASSERT_EQ(m.switches.size(), 1u);
  EXPECT_TRUE(m.switches[0].at_formation_change);
  EXPECT_FALSE(m.switches[0].judged);
  EXPECT_EQ(m.at_formation_change, 1);
  EXPECT_EQ(m.rises, 0);
}

// The acquisition out of AutonNavig (no leader yet) and a window that the
// run's end cuts short are not judged.
TEST(LyapunovMonitor, DoesNotJudgeRecoveryModesOrACutWindow) {
  const auto error = [](double t) { return 0.1 * t; };
  const FollowerLyapunov m =
      Only(MonitorLyapunov(PairSeries(error, {{"AutonNavig", 0, 0.05}, {"SB12C", 0.05, 19.8}, {"SB13C", 19.8, 20}})));
  ASSERT_EQ(m.switches.size(), 2u);
  EXPECT_FALSE(m.switches[0].judged);
  EXPECT_FALSE(m.switches[1].judged);
  EXPECT_EQ(m.rises, 0);
}

// The metrics carry the counts (run_metrics.h).
TEST(LyapunovMonitor, CountsLandInTheRunMetrics) {
  const auto error = [](double t) { return t < 12.0 ? 0.05 : 0.05 + 0.5 * (t - 12.0); };
  const RunSeries series = PairSeries(error, {{"SB13C", 0, 12}, {"S13S23C", 12, 20}});
  const RunMetrics metrics = ComputeRunMetrics(RunLog{}, series, ReportOptions{});
  ASSERT_EQ(metrics.robots.size(), 2u);
  EXPECT_FALSE(metrics.robots[0].lyapunov_rises_at_switches);  // the leader
  EXPECT_EQ(metrics.robots[1].lyapunov_rises_at_switches, 1);
  EXPECT_EQ(metrics.robots[1].lyapunov_rises_outside_obstacles, 1);
  EXPECT_EQ(metrics.robots[1].lyapunov_switches_judged, 1);
  EXPECT_EQ(metrics.robots[1].obstacle_encounters, 0);
}

}  // namespace
}  // namespace omniform::report
