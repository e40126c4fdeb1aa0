// BuildRunSeries: rows at truth samples, (l, ψ) truth / estimate / desired,
// zero-order hold with its age limit, mode intervals.
#include "omniform/report/run_series.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "report_test_util.h"

namespace omniform::report {
namespace {

using testing::kPi;
using testing::TempPath;

RunSeries SeriesOf(const testing::CircleRunSpec& spec, const std::string& name) {
  const std::string path = TempPath(name);
  testing::WriteCircleRun(path, spec);
  const RunSeries series = BuildRunSeries(ReadRunLog(path), spec.d);
  std::filesystem::remove(path);
  return series;
}

// Doubles computed by the same formulas on both sides; 1e-9 m / rad leaves
// room for the sin/cos round trip of FollowerPoseFromSeparationBearing only.
constexpr double kExact = 1e-9;

TEST(RunSeries, FollowerRowsCarryTruthEstimateAndDesiredSeparation) {
  const RunSeries series = SeriesOf({}, "series.lcm");
  ASSERT_EQ(series.robots.size(), 2u);
  EXPECT_NEAR(series.duration, 19.95, 1e-9);
  const RobotSeries& r2 = series.robots[1];
  ASSERT_EQ(r2.leaders, std::vector<int>{1});
  ASSERT_EQ(r2.rows.size(), 400u);
  for (const RobotRow& row : r2.rows) {
    const LeaderSample& s = row.leaders.at(0);
    ASSERT_TRUE(s.separation && s.bearing && s.separation_estimate && s.separation_desired);
    EXPECT_NEAR(*s.separation, 0.6, kExact);
    EXPECT_NEAR(std::abs(*s.bearing), kPi, kExact);
    EXPECT_NEAR(*s.separation_estimate, 0.63, kExact);  // 5 % long
    EXPECT_NEAR(*s.separation_desired, 0.6, 0.0);
    ASSERT_TRUE(row.v_command);
    EXPECT_DOUBLE_EQ(*row.v_command, testing::kLeaderSpeed);
  }
  EXPECT_TRUE(series.robots[0].leaders.empty());
  ASSERT_TRUE(series.real_time_factor);
  EXPECT_DOUBLE_EQ(*series.real_time_factor, 3.0);
}

TEST(RunSeries, ModeIntervalsMergeRepeatsAndCountSwitches) {
  const RunSeries series = SeriesOf({}, "modes.lcm");
  const RobotSeries& r2 = series.robots[1];
  ASSERT_EQ(r2.modes.size(), 3u);
  EXPECT_EQ(r2.mode_switches, 2);
  EXPECT_EQ(r2.modes[0].mode, "SB12C");
  EXPECT_EQ(r2.modes[1].mode, "CollisionRecovery");
  EXPECT_NEAR(r2.modes[1].start, 8.0, 1e-9);
  EXPECT_NEAR(r2.modes[1].end, 10.0, 1e-9);
  EXPECT_NEAR(r2.modes[2].end, series.duration, 1e-9);
  EXPECT_EQ(r2.rows[200].mode, "SB12C");
  EXPECT_EQ(r2.rows[170].mode, "CollisionRecovery");
  EXPECT_EQ(series.robots[0].mode_switches, 0);
}

TEST(RunSeries, AStaleOrLostEstimateIsNotUsed) {
  const std::string path = TempPath("stale.lcm");
  testing::WriteCircleRun(path);
  RunLog log = ReadRunLog(path);
  std::filesystem::remove(path);
  // Keep estimates up to t = 5 s only, and mark the one of t = 2 s lost.
  std::vector<omniform_msgs::leader_estimate_t> kept;
  for (auto e : log.estimates) {
    if (e.utime > 5'000'000) continue;
    if (e.utime == 2'000'000) e.status = omniform_msgs::leader_estimate_t::STATUS_LOST;
    kept.push_back(e);
  }
  log.estimates = kept;
  const RunSeries series = BuildRunSeries(log, 0.1);
  const auto& rows = series.robots[1].rows;
  EXPECT_TRUE(rows[100].leaders[0].separation_estimate);                // t = 5.0
  EXPECT_TRUE(rows[109].leaders[0].separation_estimate);                // held 0.45 s
  EXPECT_FALSE(rows[111].leaders[0].separation_estimate);               // 0.55 s old > kMaxSampleAge
  EXPECT_FALSE(rows[40].leaders[0].separation_estimate);                // lost
  EXPECT_TRUE(rows[41].leaders[0].separation_estimate);
  EXPECT_TRUE(rows[111].leaders[0].separation_desired);                 // the formation holds for ever
}

TEST(RunSeries, LeaderVelocityPairsEstimateWithLeaderTruth) {
  const RunSeries series = SeriesOf({}, "velocity.lcm");
  ASSERT_EQ(series.leader_velocity.size(), 1u);
  const LeaderVelocitySeries& pair = series.leader_velocity[0];
  EXPECT_EQ(pair.follower, 2);
  EXPECT_EQ(pair.leader, 1);
  ASSERT_EQ(pair.samples.size(), 400u);
  EXPECT_DOUBLE_EQ(pair.samples[7].v_estimate, 1.1 * pair.samples[7].v_true);
  EXPECT_DOUBLE_EQ(pair.samples[7].omega_estimate, 0.9 * pair.samples[7].omega_true);
}

TEST(RunSeries, RejectsANonPositiveOffset) {
  EXPECT_THAT([] { BuildRunSeries(RunLog{}, 0.0); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("d must be > 0")));
}

}  // namespace
}  // namespace omniform::report
