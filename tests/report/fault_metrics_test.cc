// The fault-aware metrics of run_metrics.h for the paper's leader-following
// experiment (§VI-B.2, Figs. 16–17: the follower restrained for 5 s): the
// nominal means (outside every fault and kFaultRecoveryGrace after it),
// fault_recovery_s / fault_recovered, and the verdict on a follower that does
// not come back, on hand-made circle runs whose truth is exact.
//
// Timing of a CircleRun: ticks of 50 ms, t = 0 … 19.95 s; with the default
// settle of 5 s the post-settle rows are t = 5.00 … 19.95 (300 rows). A fault
// of [8, 10) s excludes [8, 13) s: 100 rows, leaving 200 nominal ones.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core/persistence.hpp>

#include <filesystem>
#include <functional>
#include <stdexcept>
#include <vector>

#include "omniform/config/scenario_config.h"
#include "omniform/report/run_metrics.h"
#include "report_test_util.h"

namespace omniform::report {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using testing::TempPath;

constexpr double kTime = 1e-9;  // [s] round-off of the 50 ms ticks
constexpr double kOff = 0.9;    // [m] a separation 50 % longer than the desired 0.6 m

config::FaultConfig Fault(config::FaultType type, int robot, double start, double end) {
  config::FaultConfig fault;
  fault.type = type;
  fault.robot = robot;
  fault.start = start;
  fault.end = end;
  return fault;
}

config::FaultConfig Restraint(int robot, double start, double end) {
  return Fault(config::FaultType::kRestrain, robot, start, end);
}

/// The metrics of a CircleRun with these faults; `edit` may change the log first.
RunMetrics MetricsOf(const testing::CircleRunSpec& spec, const std::vector<config::FaultConfig>& faults,
                     const std::string& name, const std::function<void(RunLog*)>& edit = {}) {
  const std::string path = TempPath(name);
  testing::WriteCircleRun(path, spec);
  RunLog log = ReadRunLog(path);
  std::filesystem::remove(path);
  if (edit) edit(&log);
  ReportOptions options;
  options.faults = faults;
  return ComputeRunMetrics(log, BuildRunSeries(log, options.d), options);
}

const RobotMetrics& Follower(const RunMetrics& metrics) { return metrics.robots.at(1); }

/// A CircleRun without R2's collision-recovery episode: the verdict then
/// depends on the separations alone.
testing::CircleRunSpec Spec(std::vector<testing::SeparationEpisode> episodes) {
  testing::CircleRunSpec spec;
  spec.episodes = {};
  spec.separation_episodes = std::move(episodes);
  return spec;
}

TEST(FaultMetrics, NominalMeanExcludesTheFaultAndThreeSecondsAfterIt) {
  const std::vector<config::FaultConfig> faults = {Restraint(2, 8.0, 10.0)};
  // 50 % off over the whole excluded window, then at +3.5 s for 0.5 s.
  const RobotMetrics r2 = Follower(MetricsOf(Spec({{kOff, 8.0, 13.0}, {kOff, 13.5, 14.0}}), faults, "nominal.lcm"));
  ASSERT_TRUE(r2.separation_tracking_error_nominal_mean_pct && r2.separation_tracking_error_mean_pct);
  EXPECT_NEAR(*r2.separation_tracking_error_nominal_mean_pct, 100.0 * 10 * 0.5 / 200, 1e-9);
  EXPECT_NEAR(*r2.separation_tracking_error_mean_pct, 100.0 * 110 * 0.5 / 300, 1e-9);
}

TEST(FaultMetrics, TheExcludedWindowRunsFromTheFaultsStartToThreeSecondsAfterItsEnd) {
  const std::vector<config::FaultConfig> faults = {Restraint(2, 8.0, 10.0)};
  // Off at t = 12.95 (excluded) and 13.00 (nominal) only.
  const RobotMetrics end = Follower(MetricsOf(Spec({{kOff, 12.95, 13.05}}), faults, "nominal_end.lcm"));
  EXPECT_NEAR(*end.separation_tracking_error_nominal_mean_pct, 100.0 * 0.5 / 200, 1e-9);
  // Off at t = 7.95 (nominal) and 8.00 (excluded).
  const RobotMetrics start = Follower(MetricsOf(Spec({{kOff, 7.95, 8.05}}), faults, "nominal_start.lcm"));
  EXPECT_NEAR(*start.separation_tracking_error_nominal_mean_pct, 100.0 * 0.5 / 200, 1e-9);
}

TEST(FaultMetrics, NominalBearingMeanExcludesTheSameWindow) {
  constexpr double kTwentyDegrees = 20.0 * testing::kPi / 180;
  const std::vector<config::FaultConfig> faults = {Restraint(2, 8.0, 10.0)};
  testing::CircleRunSpec spec = Spec({});
  spec.bearing_episodes = {{testing::kPi - kTwentyDegrees, 8.0, 13.0}};
  const RobotMetrics r2 = Follower(MetricsOf(spec, faults, "nominal_bearing.lcm"));
  ASSERT_TRUE(r2.bearing_tracking_error_nominal_mean_deg && r2.bearing_tracking_error_mean_deg);
  EXPECT_NEAR(*r2.bearing_tracking_error_nominal_mean_deg, 0.0, 1e-6);
  EXPECT_NEAR(*r2.bearing_tracking_error_mean_deg, 20.0 * 100 / 300, 1e-6);
  EXPECT_NEAR(*r2.separation_tracking_error_nominal_mean_pct, 0.0, 1e-9);
}

TEST(FaultMetrics, AFaultOfAnyTypeOnAnyRobotIsExcludedAndOneAfterTheRunIsNot) {
  const testing::CircleRunSpec spec = Spec({{kOff, 8.0, 13.0}});
  // A dropped link of the leader, R1.
  const RobotMetrics dropped =
      Follower(MetricsOf(spec, {Fault(config::FaultType::kDrop, 1, 8.0, 10.0)}, "nominal_drop.lcm"));
  EXPECT_NEAR(*dropped.separation_tracking_error_nominal_mean_pct, 0.0, 1e-9);
  EXPECT_FALSE(dropped.fault_recovery_s) << "only a restraint has a recovery";
  // A fault that would start after the run's end excludes nothing.
  const RobotMetrics later = Follower(MetricsOf(spec, {Restraint(2, 30.0, 35.0)}, "nominal_later.lcm"));
  EXPECT_DOUBLE_EQ(*later.separation_tracking_error_nominal_mean_pct, *later.separation_tracking_error_mean_pct);
  EXPECT_FALSE(later.fault_recovery_s) << "a fault not over within the run has no recovery";
}

TEST(FaultMetrics, WithoutFaultsTheNominalMeansAreTheOrdinaryOnes) {
  const RunMetrics m = MetricsOf(Spec({{kOff, 8.0, 13.0}}), {}, "nominal_none.lcm");
  const RobotMetrics& r2 = Follower(m);
  EXPECT_DOUBLE_EQ(*r2.separation_tracking_error_nominal_mean_pct, *r2.separation_tracking_error_mean_pct);
  EXPECT_DOUBLE_EQ(*r2.bearing_tracking_error_nominal_mean_deg, *r2.bearing_tracking_error_mean_deg);
  EXPECT_FALSE(r2.fault_recovery_s);
  EXPECT_FALSE(r2.fault_recovered);
  ASSERT_EQ(m.leader_velocity.size(), 1u);
  EXPECT_DOUBLE_EQ(*m.leader_velocity[0].v_error_nominal_mean_pct, *m.leader_velocity[0].v_error_mean_pct);
  EXPECT_DOUBLE_EQ(*m.leader_velocity[0].omega_error_nominal_mean_pct, *m.leader_velocity[0].omega_error_mean_pct);
  // The lead robot has no leader: no tracking error of either kind.
  EXPECT_FALSE(m.robots[0].separation_tracking_error_nominal_mean_pct);
}

TEST(FaultMetrics, NominalLeaderVelocityErrorExcludesTheFaultWindow) {
  // The estimate of R1's v is 3x the truth (200 % off) while the fault and its
  // grace last, 10 % long otherwise; ω 10 % short throughout.
  const auto tripled = [](RunLog* log) {
    for (auto& estimate : log->estimates) {
      if (estimate.utime >= 8'000'000 && estimate.utime < 13'000'000) estimate.leader_v = 3.0 * testing::kLeaderSpeed;
    }
  };
  const RunMetrics m = MetricsOf(Spec({}), {Restraint(2, 8.0, 10.0)}, "nominal_velocity.lcm", tripled);
  ASSERT_EQ(m.leader_velocity.size(), 1u);
  const LeaderVelocityMetrics& r2 = m.leader_velocity[0];
  ASSERT_TRUE(r2.v_error_nominal_mean_pct && r2.omega_error_nominal_mean_pct);
  EXPECT_NEAR(*r2.v_error_nominal_mean_pct, 10.0, 1e-9);
  EXPECT_NEAR(*r2.v_error_mean_pct, 100.0 * (200 * 0.1 + 100 * 2.0) / 300, 1e-9);
  EXPECT_NEAR(*r2.omega_error_nominal_mean_pct, 10.0, 1e-9);
  EXPECT_NEAR(*r2.omega_error_mean_pct, 10.0, 1e-9);
}

TEST(FaultMetrics, RecoveryIsMeasuredToTheTickFromTheFaultsEnd) {
  const std::vector<config::FaultConfig> faults = {Restraint(2, 8.0, 10.0)};
  const RunMetrics m = MetricsOf(Spec({{kOff, 8.0, 11.3}}), faults, "recovery.lcm");
  const RobotMetrics& r2 = Follower(m);
  ASSERT_TRUE(r2.fault_recovery_s && r2.fault_recovered);
  EXPECT_NEAR(*r2.fault_recovery_s, 1.3, kTime);
  EXPECT_TRUE(*r2.fault_recovered);
  EXPECT_TRUE(*m.success) << m.verdict;
  EXPECT_FALSE(m.robots[0].fault_recovery_s) << "the lead robot is no follower";
  // Back at once when the follower is within 10 % as the restraint ends.
  EXPECT_NEAR(*Follower(MetricsOf(Spec({{kOff, 8.0, 10.0}}), faults, "recovery_none.lcm")).fault_recovery_s, 0.0,
              kTime);
}

TEST(FaultMetrics, RecoveryNeedsOneSecondWithinTenPercent) {
  const std::vector<config::FaultConfig> faults = {Restraint(2, 8.0, 10.0)};
  // Within for 11.30 … 12.25 (0.95 s), out at 12.30, within from 12.35 on.
  EXPECT_NEAR(*Follower(MetricsOf(Spec({{kOff, 8.0, 11.3}, {kOff, 12.3, 12.35}}), faults, "hold_short.lcm"))
                   .fault_recovery_s,
              2.35, kTime);
  // Within for 11.30 … 12.30 (1 s), out at 12.35: back at 11.30.
  EXPECT_NEAR(*Follower(MetricsOf(Spec({{kOff, 8.0, 11.3}, {kOff, 12.35, 12.4}}), faults, "hold_exact.lcm"))
                   .fault_recovery_s,
              1.3, kTime);
  // 11.7 % off is out, 8.3 % is within.
  EXPECT_NEAR(*Follower(MetricsOf(Spec({{kOff, 8.0, 11.0}, {0.67, 11.0, 12.0}, {0.65, 12.0, 100.0}}), faults,
                                  "hold_threshold.lcm"))
                   .fault_recovery_s,
              2.0, kTime);
}

TEST(FaultMetrics, RecoveryIsTheWorstOverTheRestraintsOfTheFollowerAndItsLeaders) {
  const testing::CircleRunSpec spec = Spec({{kOff, 6.0, 7.5}, {kOff, 12.0, 14.2}});
  const std::vector<config::FaultConfig> faults = {
      Restraint(2, 6.0, 7.0),                            // the follower: back 0.5 s after
      Restraint(1, 12.0, 13.0),                          // its leader: back 1.2 s after
      Restraint(3, 15.0, 16.0),                          // not of its team
      Fault(config::FaultType::kDelay, 2, 15.0, 16.0)};  // no restraint
  const RobotMetrics r2 = Follower(MetricsOf(spec, faults, "recovery_worst.lcm"));
  EXPECT_NEAR(*r2.fault_recovery_s, 1.2, kTime);
  EXPECT_TRUE(*r2.fault_recovered);
}

TEST(FaultMetrics, AFollowerThatNeverComesBackFailsTheRun) {
  const RunMetrics m = MetricsOf(Spec({{kOff, 8.0, 100.0}}), {Restraint(2, 8.0, 10.0)}, "recovery_never.lcm");
  const RobotMetrics& r2 = Follower(m);
  EXPECT_NEAR(*r2.fault_recovery_s, 19.95 - 10.0, kTime);  // to the end of the run
  EXPECT_FALSE(*r2.fault_recovered);
  EXPECT_FALSE(*m.success);
  EXPECT_THAT(m.verdict, HasSubstr("R2 not back in formation after the restraint that ended at 10.00 s"));
  // Off by less than the final window's 5 %, but more than 10 % once a second:
  // the recovery alone fails the run.
  testing::CircleRunSpec wiggle = Spec({{kOff, 8.0, 10.0}});
  for (double t = 10.0; t < 20.0; t += 1.0) wiggle.separation_episodes.push_back({0.72, t + 0.5, t + 0.55});
  const RunMetrics wiggling = MetricsOf(wiggle, {Restraint(2, 8.0, 10.0)}, "recovery_wiggle.lcm");
  EXPECT_FALSE(*Follower(wiggling).fault_recovered);
  EXPECT_EQ(wiggling.verdict, "failed: R2 not back in formation after the restraint that ended at 10.00 s");
}

TEST(FaultMetrics, ARestraintEndingTooCloseToTheRunsEndIsNotJudged) {
  // Ends 2.95 s before the run does: less than kFaultRecoveryGrace + kRecoveryHold.
  const RunMetrics m = MetricsOf(Spec({{kOff, 15.0, 100.0}}), {Restraint(2, 15.0, 17.0)}, "recovery_late.lcm");
  EXPECT_NEAR(*Follower(m).fault_recovery_s, 2.95, kTime);
  EXPECT_FALSE(*Follower(m).fault_recovered);
  EXPECT_THAT(m.verdict, Not(HasSubstr("not back in formation")));
  EXPECT_THAT(m.verdict, HasSubstr("final_separation_error_pct"));
}

TEST(FaultMetrics, JsonHasTheFaultAwareKeys) {
  const RunMetrics m = MetricsOf(Spec({{kOff, 8.0, 11.3}}), {Restraint(2, 8.0, 10.0)}, "fault_json.lcm");
  const std::string json = TempPath("fault.json");
  ASSERT_TRUE(WriteMetricsJson(m, json));
  cv::FileStorage fs(json, cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  ASSERT_TRUE(fs.isOpened());
  const cv::FileNode r2 = fs["robots"][1];
  EXPECT_NEAR(static_cast<double>(r2["separation_tracking_error_nominal_mean_pct"]), 0.0, 1e-9);
  EXPECT_FALSE(r2["bearing_tracking_error_nominal_mean_deg"].empty());
  EXPECT_NEAR(static_cast<double>(r2["fault_recovery_s"]), 1.3, kTime);
  EXPECT_EQ(static_cast<int>(r2["fault_recovered"]), 1);
  EXPECT_TRUE(fs["robots"][0]["fault_recovery_s"].empty());
  const cv::FileNode velocity = fs["leader_velocity"][0];
  EXPECT_NEAR(static_cast<double>(velocity["v_error_nominal_mean_pct"]), 10.0, 1e-9);
  EXPECT_NEAR(static_cast<double>(velocity["omega_error_nominal_mean_pct"]), 10.0, 1e-9);
  fs.release();
  std::filesystem::remove(json);
}

TEST(FaultMetrics, TheLeaderFollowingConfigsRestraintReachesTheReport) {
  const ReportOptions options = ReportOptionsFromConfig(
      config::LoadScenarioConfig(std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_leader_following.yaml"));
  ASSERT_EQ(options.faults.size(), 1u);
  EXPECT_EQ(options.faults[0].type, config::FaultType::kRestrain);
  EXPECT_EQ(options.faults[0].robot, 2);
  EXPECT_DOUBLE_EQ(options.faults[0].start, 65.0);
  EXPECT_DOUBLE_EQ(options.faults[0].end, 70.0);
}

TEST(FaultMetrics, AFaultWithoutADurationIsRefused) {
  ReportOptions options;
  options.faults = {Restraint(2, 10.0, 10.0)};
  try {
    ComputeRunMetrics(RunLog{}, RunSeries{}, options);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("report fault of robot 2 must have finite start < end"));
  }
}

}  // namespace
}  // namespace omniform::report
