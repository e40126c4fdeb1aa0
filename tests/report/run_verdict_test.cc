// The verdict of a run (run_metrics.h): formation_held_fraction,
// planned_excursion_s, final_separation_error_pct, longest_recovery_s and
// success, on hand-made circle runs whose truth is exact by construction.
//
// Timing of a CircleRun: ticks of 50 ms, t = 0 … 19.95 s; with the default
// settle of 5 s the post-settle rows are t = 5.00 … 19.95, each weighing
// 50 ms but the last (the run's end): 14.95 s in all. The final window is
// t ≥ 19.95 − 5 = 14.95 s.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core/persistence.hpp>

#include <algorithm>
#include <filesystem>

#include "omniform/report/run_metrics.h"
#include "report_test_util.h"

namespace omniform::report {
namespace {

using ::testing::HasSubstr;
using testing::TempPath;

constexpr double kPostSettle = 14.95;  // [s]
constexpr double kTime = 1e-9;         // [s] round-off of the 50 ms ticks

RunMetrics MetricsOf(const testing::CircleRunSpec& spec, const std::string& name) {
  const std::string path = TempPath(name);
  testing::WriteCircleRun(path, spec);
  const RunLog log = ReadRunLog(path);
  std::filesystem::remove(path);
  const ReportOptions options;
  return ComputeRunMetrics(log, BuildRunSeries(log, options.d), options);
}

const RobotMetrics& Follower(const RunMetrics& metrics) { return metrics.robots.at(1); }

TEST(RunVerdict, FollowerOnTheShapeHoldsItAndTheRunSucceeds) {
  const RunMetrics m = MetricsOf({}, "verdict_exact.lcm");
  const RobotMetrics& r2 = Follower(m);
  ASSERT_TRUE(r2.formation_held_fraction && r2.planned_excursion_s && r2.final_separation_error_pct &&
              r2.longest_recovery_s);
  EXPECT_DOUBLE_EQ(*r2.formation_held_fraction, 1.0);
  EXPECT_NEAR(*r2.planned_excursion_s, 0.0, kTime);
  EXPECT_NEAR(*r2.final_separation_error_pct, 0.0, 1e-9);
  EXPECT_NEAR(*r2.longest_recovery_s, 2.0, kTime);  // CollisionRecovery in [8, 10) s
  ASSERT_TRUE(m.success);
  EXPECT_TRUE(*m.success) << m.verdict;
  EXPECT_EQ(m.verdict, "success");
  // The lead robot is no follower: the verdict's keys do not apply to it.
  EXPECT_FALSE(m.robots[0].formation_held_fraction);
  EXPECT_FALSE(m.robots[0].planned_excursion_s);
  EXPECT_FALSE(m.robots[0].final_separation_error_pct);
  EXPECT_FALSE(m.robots[0].longest_recovery_s);
}

TEST(RunVerdict, LeavingTheShapeOutsideAPlannedModeCostsHeldTime) {
  testing::CircleRunSpec spec;
  spec.episodes = {};
  spec.separation_episodes = {{0.9, 8.0, 10.0}};  // 50 % long for 2 s
  const RobotMetrics r2 = Follower(MetricsOf(spec, "verdict_off.lcm"));
  EXPECT_NEAR(*r2.formation_held_fraction, (kPostSettle - 2.0) / kPostSettle, 1e-9);
  EXPECT_NEAR(*r2.planned_excursion_s, 0.0, kTime);
}

TEST(RunVerdict, AnObstacleAvoidanceEpisodeIsExcludedFromHeldTime) {
  testing::CircleRunSpec spec;
  spec.episodes = {{"SD12oC", 8.0, 10.0}};
  spec.separation_episodes = {{0.9, 8.0, 10.0}};  // off the shape while it avoids the obstacle
  const RobotMetrics r2 = Follower(MetricsOf(spec, "verdict_sdoc.lcm"));
  EXPECT_DOUBLE_EQ(*r2.formation_held_fraction, 1.0);
  EXPECT_NEAR(*r2.planned_excursion_s, 2.0, kTime);
  EXPECT_NEAR(*r2.longest_recovery_s, 0.0, kTime);  // SDoC is no recovery
}

TEST(RunVerdict, HeldNeedsTheBearingWithinTenDegreesToo) {
  testing::CircleRunSpec spec;
  spec.follower_psi = testing::kPi - 12.0 * testing::kPi / 180;  // separation exact, bearing 12° off
  EXPECT_DOUBLE_EQ(*Follower(MetricsOf(spec, "verdict_bearing_off.lcm")).formation_held_fraction, 0.0);
  spec.follower_psi = testing::kPi - 8.0 * testing::kPi / 180;
  spec.follower_l = 0.65;  // 8.3 % long, 8° off: within both tolerances
  EXPECT_DOUBLE_EQ(*Follower(MetricsOf(spec, "verdict_bearing_in.lcm")).formation_held_fraction, 1.0);
}

TEST(RunVerdict, AnEdgeThatHoldsSeparationsOnlyIsNotHeldToItsBearing) {
  testing::CircleRunSpec spec;
  spec.follower_psi = testing::kPi - 12.0 * testing::kPi / 180;  // separation exact, bearing 12° off
  spec.edge_controller = omniform_msgs::formation_edge_t::CONTROLLER_SSC;
  EXPECT_DOUBLE_EQ(*Follower(MetricsOf(spec, "verdict_ssc.lcm")).formation_held_fraction, 1.0);
  spec.edge_controller = omniform_msgs::formation_edge_t::CONTROLLER_DILATION;
  EXPECT_DOUBLE_EQ(*Follower(MetricsOf(spec, "verdict_dilation.lcm")).formation_held_fraction, 0.0);
}

TEST(RunVerdict, TheSecondsAfterAFormationChangeArePlanned) {
  testing::CircleRunSpec spec;
  spec.formation_changes = {12.0};
  spec.separation_episodes = {{0.9, 12.0, 12.0 + kFormationChangeGrace}};
  const RobotMetrics changed = Follower(MetricsOf(spec, "verdict_change.lcm"));
  EXPECT_DOUBLE_EQ(*changed.formation_held_fraction, 1.0);
  EXPECT_NEAR(*changed.planned_excursion_s, kFormationChangeGrace, kTime);

  spec.repeat_formation_seq = true;  // the same formation again: no change
  const RobotMetrics repeated = Follower(MetricsOf(spec, "verdict_repeat.lcm"));
  EXPECT_NEAR(*repeated.planned_excursion_s, 0.0, kTime);
  EXPECT_NEAR(*repeated.formation_held_fraction, (kPostSettle - kFormationChangeGrace) / kPostSettle, 1e-9);
}

TEST(RunVerdict, ARecoveryLongerThanThreeSecondsFailsTheRun) {
  testing::CircleRunSpec spec;
  spec.episodes = {{"CollisionRecovery", 8.0, 10.5}};
  const RunMetrics short_one = MetricsOf(spec, "verdict_recovery_short.lcm");
  EXPECT_NEAR(*Follower(short_one).longest_recovery_s, 2.5, kTime);
  EXPECT_TRUE(*short_one.success) << short_one.verdict;

  spec.episodes = {{"CollisionRecovery", 8.0, 11.5}};
  const RunMetrics long_one = MetricsOf(spec, "verdict_recovery_long.lcm");
  EXPECT_NEAR(*Follower(long_one).longest_recovery_s, 3.5, kTime);
  EXPECT_FALSE(*long_one.success);
  EXPECT_EQ(long_one.verdict, "failed: R2 longest_recovery_s 3.50 > 3.00");
}

TEST(RunVerdict, CollisionRecoveryThenAutonomousNavigationIsOneStretch) {
  testing::CircleRunSpec spec;
  spec.episodes = {{"CollisionRecovery", 8.0, 10.0}, {"AutonNavig", 10.0, 11.5}, {"CollisionRecovery", 14.0, 15.0}};
  const RunMetrics m = MetricsOf(spec, "verdict_stretch.lcm");
  EXPECT_NEAR(*Follower(m).longest_recovery_s, 3.5, kTime);
  EXPECT_FALSE(*m.success);
}

// The AutonNavig a follower starts in (no leader estimated yet) is its
// acquisition, not a recovery; one that never ends is.
TEST(RunVerdict, TheStartUpAutonomousNavigationIsAcquisitionNotRecovery) {
  testing::CircleRunSpec spec;
  spec.episodes = {{"AutonNavig", 0.0, 0.1}, {"CollisionRecovery", 8.0, 10.0}};
  const RunMetrics m = MetricsOf(spec, "verdict_acquisition.lcm");
  ASSERT_TRUE(Follower(m).acquisition_s);
  EXPECT_NEAR(*Follower(m).acquisition_s, 0.1, kTime);
  EXPECT_NEAR(*Follower(m).longest_recovery_s, 2.0, kTime);

  spec.episodes = {{"AutonNavig", 0.0, 20.0}};
  const RunMetrics never = MetricsOf(spec, "verdict_never_acquired.lcm");
  EXPECT_FALSE(Follower(never).acquisition_s);
  EXPECT_NEAR(*Follower(never).longest_recovery_s, 19.95, kTime);
  EXPECT_FALSE(*never.success);

  spec.episodes = {{"CollisionRecovery", 0.0, 1.0}, {"AutonNavig", 1.0, 4.5}};
  const RunMetrics collided = MetricsOf(spec, "verdict_start_collision.lcm");
  EXPECT_FALSE(Follower(collided).acquisition_s);
  EXPECT_NEAR(*Follower(collided).longest_recovery_s, 4.5, kTime);
}

TEST(RunVerdict, ReversingIsTheTimeTheTruckDroveBackwards) {
  testing::CircleRunSpec spec;
  const RunMetrics forwards = MetricsOf(spec, "verdict_forwards.lcm");
  ASSERT_TRUE(Follower(forwards).reversing_s);
  EXPECT_NEAR(*Follower(forwards).reversing_s, 0.0, kTime);
  spec.reversing = {{6.0, 7.0}, {12.0, 12.5}};
  const RunMetrics backwards = MetricsOf(spec, "verdict_reversing.lcm");
  EXPECT_NEAR(*Follower(backwards).reversing_s, 1.5, kTime);
}

TEST(RunVerdict, FinalSeparationErrorIsTheLastFiveSecondsMean) {
  testing::CircleRunSpec spec;
  spec.separation_episodes = {{0.64, 14.9, 100.0}};  // 6.7 % long from before the final window on
  const RunMetrics failing = MetricsOf(spec, "verdict_final_long.lcm");
  EXPECT_NEAR(*Follower(failing).final_separation_error_pct, 100.0 * 0.04 / 0.6, 1e-9);
  EXPECT_FALSE(*failing.success);
  EXPECT_THAT(failing.verdict, HasSubstr("R2 final_separation_error_pct 6.67 > 5.00"));
  // Off before the window: the final error does not see it, the held fraction does.
  spec.separation_episodes = {{0.64, 6.0, 10.0}, {0.62, 14.9, 100.0}};  // then 3.3 % long
  const RunMetrics passing = MetricsOf(spec, "verdict_final_short.lcm");
  EXPECT_NEAR(*Follower(passing).final_separation_error_pct, 100.0 * 0.02 / 0.6, 1e-9);
  EXPECT_TRUE(*passing.success) << passing.verdict;
  EXPECT_NEAR(*Follower(passing).formation_held_fraction, 1.0, 1e-12);  // 6.7 % and 3.3 % are within 10 %
}

TEST(RunVerdict, ACollisionFailsTheRun) {
  testing::CircleRunSpec spec;
  spec.follower_l = spec.early_follower_l = spec.desired_l = 0.3;  // centres 0.4 m apart, trucks 0.5 m long
  const RunMetrics m = MetricsOf(spec, "verdict_collision.lcm");
  ASSERT_EQ(m.collisions_robot_robot, 1);
  EXPECT_FALSE(*m.success);
  EXPECT_EQ(m.verdict, "failed: collisions robot_robot 1");
}

TEST(RunVerdict, AFollowerWithoutSeparationInTheFinalWindowFails) {
  const std::string path = TempPath("verdict_no_final.lcm");
  testing::WriteCircleRun(path);
  RunLog log = ReadRunLog(path);
  std::filesystem::remove(path);
  // R1's truth stops at 14 s: R2 has no separation to its leader after it.
  log.truths.erase(std::remove_if(log.truths.begin(), log.truths.end(),
                                  [](const auto& truth) { return truth.robot == 1 && truth.utime >= 14'000'000; }),
                   log.truths.end());
  const RunMetrics m = ComputeRunMetrics(log, BuildRunSeries(log, 0.1), {});
  EXPECT_FALSE(Follower(m).final_separation_error_pct);
  EXPECT_FALSE(*m.success);
  EXPECT_THAT(m.verdict, HasSubstr("R2 final_separation_error_pct unknown"));
}

TEST(RunVerdict, ARunWithoutTruthHasNoVerdict) {
  const RunMetrics m = ComputeRunMetrics(RunLog{}, RunSeries{}, {});
  EXPECT_FALSE(m.success);
  EXPECT_TRUE(m.verdict.empty());
}

TEST(RunVerdict, ModeNamesOfTheSwitchingStrategy) {
  for (const char* mode : {"SDoC", "SD23oC", "SD12oC", "formation/SD13oC"}) {
    EXPECT_TRUE(IsObstacleAvoidanceMode(mode)) << mode;
  }
  for (const char* mode : {"SB12C", "S13S23C", "AutonNavig", "CollisionRecovery", "SDoCx", "SD", ""}) {
    EXPECT_FALSE(IsObstacleAvoidanceMode(mode)) << mode;
  }
  EXPECT_TRUE(IsRecoveryMode("CollisionRecovery"));
  EXPECT_TRUE(IsRecoveryMode("AutonNavig"));
  EXPECT_TRUE(IsRecoveryMode("formation/AutonNavig"));
  EXPECT_FALSE(IsRecoveryMode("SB12C"));
  EXPECT_FALSE(IsRecoveryMode("FollowReference"));
}

TEST(RunVerdict, JsonHasTheVerdictKeys) {
  testing::CircleRunSpec spec;
  spec.episodes = {{"CollisionRecovery", 8.0, 11.5}};
  const RunMetrics m = MetricsOf(spec, "verdict_json.lcm");
  const std::string json = TempPath("verdict.json");
  ASSERT_TRUE(WriteMetricsJson(m, json));
  cv::FileStorage fs(json, cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_EQ(static_cast<int>(fs["success"]), 0);
  EXPECT_EQ(static_cast<std::string>(fs["verdict"]), "failed: R2 longest_recovery_s 3.50 > 3.00");
  const cv::FileNode r2 = fs["robots"][1];
  EXPECT_DOUBLE_EQ(static_cast<double>(r2["formation_held_fraction"]), 1.0);
  EXPECT_NEAR(static_cast<double>(r2["planned_excursion_s"]), 0.0, kTime);
  EXPECT_NEAR(static_cast<double>(r2["final_separation_error_pct"]), 0.0, 1e-9);
  EXPECT_NEAR(static_cast<double>(r2["longest_recovery_s"]), 3.5, kTime);
  EXPECT_TRUE(fs["robots"][0]["formation_held_fraction"].empty());
  fs.release();
  std::filesystem::remove(json);
}

// A team of hundreds fails in hundreds of ways: the verdict names the first
// kVerdictFailures and counts the rest, and stays readable by cv::FileStorage
// (which refuses strings beyond 4 KB: the sweep read such runs as not run).
TEST(RunVerdict, AVerdictOfManyFailuresNamesTheFirstAndCountsTheRest) {
  std::vector<std::string> failures;
  for (int r = 2; r <= 400; ++r) failures.push_back("R" + std::to_string(r) + " final_separation_error_pct 12.34 > 5.00");
  const std::string verdict = ComposeVerdict(failures);
  EXPECT_THAT(verdict, HasSubstr("failed: R2 final_separation_error_pct"));
  EXPECT_THAT(verdict, HasSubstr("R13 final"));
  EXPECT_EQ(std::string::npos, verdict.find("R14 final"));
  EXPECT_THAT(verdict, HasSubstr("; and 387 more"));
  const std::string path = TempPath("verdict_long.json");
  {
    cv::FileStorage out(path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_JSON);
    out << "verdict" << verdict;
  }
  cv::FileStorage in(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  EXPECT_EQ(verdict, static_cast<std::string>(in["verdict"]));
  std::filesystem::remove(path);
  EXPECT_EQ("success", ComposeVerdict({}));
}

}  // namespace
}  // namespace omniform::report
