// ComputeRunMetrics and WriteMetricsJson on hand-made runs with known truth.
#include "omniform/report/run_metrics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core/persistence.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include "report/strict_json.h"
#include "report_test_util.h"

namespace omniform::report {
namespace {

using testing::kPi;
using testing::TempPath;

RunMetrics MetricsOf(const testing::CircleRunSpec& spec, const std::string& name, ReportOptions options = {}) {
  const std::string path = TempPath(name);
  testing::WriteCircleRun(path, spec);
  const RunLog log = ReadRunLog(path);
  std::filesystem::remove(path);
  return ComputeRunMetrics(log, BuildRunSeries(log, options.d), options);
}

// Each figure below is made exact by construction; 1e-9 covers round-off
// in the sin/cos of the hand-made poses.
constexpr double kExact = 1e-9;

TEST(RunMetrics, FollowerAtExactlyTheDesiredShapeHasZeroTrackingError) {
  const RunMetrics m = MetricsOf({}, "exact.lcm");
  ASSERT_EQ(m.robots.size(), 2u);
  const RobotMetrics& r2 = m.robots[1];
  ASSERT_TRUE(r2.separation_tracking_error_mean_pct && r2.bearing_tracking_error_mean_deg);
  EXPECT_NEAR(*r2.separation_tracking_error_mean_pct, 0.0, kExact);
  EXPECT_NEAR(*r2.bearing_tracking_error_mean_deg, 0.0, kExact);
  ASSERT_TRUE(r2.separation_estimate_error_mean_pct);
  EXPECT_NEAR(*r2.separation_estimate_error_mean_pct, 5.0, kExact);
  // The lead robot has no leader: its separation keys do not apply.
  EXPECT_FALSE(m.robots[0].separation_tracking_error_mean_pct);
  EXPECT_FALSE(m.robots[0].separation_estimate_error_mean_pct);
  EXPECT_FALSE(m.robots[0].bearing_tracking_error_mean_deg);
}

TEST(RunMetrics, SeparationAndBearingOffsetsAreMeasuredInTheirUnits) {
  testing::CircleRunSpec spec;
  spec.follower_l = 0.66;                      // 10 % long
  spec.follower_psi = kPi - 10.0 * kPi / 180;  // 10° off
  const RunMetrics m = MetricsOf(spec, "offset.lcm");
  EXPECT_NEAR(*m.robots[1].separation_tracking_error_mean_pct, 10.0, kExact);
  EXPECT_NEAR(*m.robots[1].bearing_tracking_error_mean_deg, 10.0, kExact);
}

// §VI-B.2 (Fig. 15): the signed offset while robot 1 moves, > 0 trailing farther.
TEST(RunMetrics, SignedSeparationErrorWhileTheLeaderMovesKeepsItsSign) {
  testing::CircleRunSpec spec;
  spec.follower_l = 0.66;  // 10 % long
  EXPECT_NEAR(*MetricsOf(spec, "long.lcm").robots[1].separation_error_moving_signed_mean_pct, 10.0, kExact);
  spec.follower_l = 0.54;  // 10 % short
  const RunMetrics shorter = MetricsOf(spec, "short.lcm");
  EXPECT_NEAR(*shorter.robots[1].separation_error_moving_signed_mean_pct, -10.0, kExact);
  EXPECT_FALSE(shorter.robots[0].separation_error_moving_signed_mean_pct);  // the leader has no leader
}

TEST(RunMetrics, MeansExcludeTheSettlingTime) {
  testing::CircleRunSpec spec;
  spec.early_follower_l = 1.2;  // 100 % long for t < 5 s
  EXPECT_NEAR(*MetricsOf(spec, "settle.lcm").robots[1].separation_tracking_error_mean_pct, 0.0, kExact);
  ReportOptions no_settle;
  no_settle.settle = 0.0;
  // 100 of the 400 rows are 100 % off.
  EXPECT_NEAR(*MetricsOf(spec, "nosettle.lcm", no_settle).robots[1].separation_tracking_error_mean_pct, 25.0, 1e-6);
}

TEST(RunMetrics, ModesCountSwitchesAndTimeInModeSumsToTheRunAfterSettle) {
  const RunMetrics m = MetricsOf({}, "modes.lcm");
  const RobotMetrics& r2 = m.robots[1];
  ASSERT_TRUE(r2.mode_switches);
  EXPECT_EQ(*r2.mode_switches, 2);
  ASSERT_EQ(r2.time_in_mode_s.size(), 2u);
  EXPECT_NEAR(r2.time_in_mode_s.at("CollisionRecovery"), 2.0, kExact);
  EXPECT_NEAR(r2.time_in_mode_s.at("SB12C"), 3.0 + 9.95, kExact);
  EXPECT_NEAR(r2.time_in_mode_s.at("SB12C") + r2.time_in_mode_s.at("CollisionRecovery"), m.duration_s - 5.0, kExact);
  EXPECT_NEAR(m.robots[0].time_in_mode_s.at("AutonNavig"), m.duration_s - 5.0, kExact);

  testing::CircleRunSpec no_modes;
  no_modes.modes = false;
  const RunMetrics without = MetricsOf(no_modes, "nomodes.lcm");
  EXPECT_FALSE(without.robots[1].mode_switches);
  EXPECT_TRUE(without.robots[1].time_in_mode_s.empty());
}

TEST(RunMetrics, LeaderVelocityLocalizerFramesAndCollisions) {
  const RunMetrics m = MetricsOf({}, "all.lcm");
  ASSERT_EQ(m.leader_velocity.size(), 1u);
  EXPECT_EQ(m.leader_velocity[0].follower, 2);
  EXPECT_NEAR(*m.leader_velocity[0].v_error_mean_pct, 10.0, kExact);
  EXPECT_NEAR(*m.leader_velocity[0].omega_error_mean_pct, 10.0, kExact);
  ASSERT_TRUE(m.triangulation && m.pairwise);
  EXPECT_NEAR(m.triangulation->time_s, 5.0, kExact);  // [5, 10) s
  EXPECT_NEAR(m.pairwise->time_s, 9.95, kExact);      // [10, 19.95] s
  EXPECT_NEAR(*m.triangulation->range_error_mean_pct, 2.0, kExact);
  EXPECT_NEAR(*m.pairwise->range_error_mean_pct, 4.0, kExact);
  EXPECT_EQ(m.frames_rendered, 800);
  EXPECT_EQ(m.frames_rejected, 80);  // every 5th of 400
  EXPECT_EQ(m.frames_corrupted, 0);  // the truth says every frame was clean
  EXPECT_EQ(m.collisions_robot_robot, 0);
  EXPECT_FALSE(m.collisions_robot_obstacle);  // no config: obstacles unknown
  EXPECT_DOUBLE_EQ(*m.real_time_factor, 3.0);
  EXPECT_NEAR(m.duration_s, 19.95, kExact);
}

TEST(RunMetrics, StraightLeaderHasNoAngularVelocityErrorToReport) {
  // A leader with ω = 0 makes a relative ω error meaningless: omitted.
  const std::string path = TempPath("straight.lcm");
  testing::WriteCircleRun(path);
  RunLog log = ReadRunLog(path);
  std::filesystem::remove(path);
  for (auto& truth : log.truths) truth.omega = 0.0;
  const RunMetrics m = ComputeRunMetrics(log, BuildRunSeries(log, 0.1), {});
  ASSERT_EQ(m.leader_velocity.size(), 1u);
  EXPECT_TRUE(m.leader_velocity[0].v_error_mean_pct);
  EXPECT_FALSE(m.leader_velocity[0].omega_error_mean_pct);
}

TEST(RunMetrics, JsonIsStrictJsonWithBooleansAndNoNonFiniteNumber) {
  RunMetrics m = MetricsOf({}, "strict.lcm");
  m.scenario = "the user's \"circle\"\t\\";
  m.robots[1].fault_recovery_s = 1.25;
  m.robots[1].fault_recovered = false;
  m.robots[1].formation_held_fraction = std::nan("");  // a mean over nothing: does not apply
  m.real_time_factor = std::numeric_limits<double>::infinity();
  const std::string path = TempPath("strict.json");
  ASSERT_TRUE(WriteMetricsJson(m, path));
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  testing::JsonValue json;
  std::string error;
  ASSERT_TRUE(testing::ParseStrictJson(text, &json, &error)) << error << "\n" << text;
  EXPECT_EQ(json.Find("scenario")->text, m.scenario);
  ASSERT_NE(json.Find("success"), nullptr);
  EXPECT_EQ(json.Find("success")->type, testing::JsonValue::Type::kBool);
  EXPECT_EQ(json.Find("success")->boolean, *m.success);
  EXPECT_EQ(json.Find("real_time_factor"), nullptr);
  const testing::JsonValue& r2 = json.Find("robots")->items.at(1);
  ASSERT_NE(r2.Find("fault_recovered"), nullptr);
  EXPECT_EQ(r2.Find("fault_recovered")->type, testing::JsonValue::Type::kBool);
  EXPECT_FALSE(r2.Find("fault_recovered")->boolean);
  EXPECT_EQ(r2.Find("formation_held_fraction"), nullptr);
  EXPECT_TRUE(r2.Find("id")->IsInteger());
  EXPECT_TRUE(json.Find("frames")->Find("rendered")->IsInteger());
  // formation_sweep's reader, cv::FileStorage, reads it all.
  cv::FileStorage fs(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  EXPECT_EQ(static_cast<std::string>(fs["scenario"]), m.scenario);
  EXPECT_EQ(static_cast<int>(fs["robots"][1]["fault_recovered"]), 0);
  std::filesystem::remove(path);
}

TEST(RunMetrics, JsonHasTheContractKeysAndOmitsWhatDoesNotApply) {
  RunMetrics m = MetricsOf({}, "json.lcm");
  m.scenario = "circle";
  m.robots[1].time_in_mode_s["formation/SBC"] = 1.5;  // written as formation_SBC, as the keys always were
  const std::string json = TempPath("metrics.json");
  ASSERT_TRUE(WriteMetricsJson(m, json));
  cv::FileStorage fs(json, cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_EQ(static_cast<std::string>(fs["scenario"]), "circle");
  EXPECT_NEAR(static_cast<double>(fs["duration_s"]), 19.95, 1e-12);
  EXPECT_DOUBLE_EQ(static_cast<double>(fs["real_time_factor"]), 3.0);
  EXPECT_EQ(static_cast<int>(fs["collisions"]["robot_robot"]), 0);
  EXPECT_TRUE(fs["collisions"]["robot_obstacle"].empty());
  EXPECT_EQ(static_cast<int>(fs["frames"]["rendered"]), 800);
  EXPECT_EQ(static_cast<int>(fs["frames"]["rejected"]), 80);
  EXPECT_EQ(static_cast<int>(fs["frames"]["corrupted"]), 0);
  EXPECT_TRUE(fs["object"].empty());  // no SIM.OBJECT_TRUTH: the group does not apply
  const cv::FileNode robots = fs["robots"];
  ASSERT_EQ(robots.size(), 2u);
  EXPECT_EQ(static_cast<int>(robots[0]["id"]), 1);
  EXPECT_TRUE(robots[0]["separation_tracking_error_mean_pct"].empty());
  EXPECT_EQ(static_cast<int>(robots[1]["id"]), 2);
  EXPECT_NEAR(static_cast<double>(robots[1]["separation_tracking_error_mean_pct"]), 0.0, kExact);
  EXPECT_NEAR(static_cast<double>(robots[1]["separation_estimate_error_mean_pct"]), 5.0, kExact);
  EXPECT_NEAR(static_cast<double>(robots[1]["bearing_tracking_error_mean_deg"]), 0.0, kExact);
  EXPECT_EQ(static_cast<int>(robots[1]["mode_switches"]), 2);
  EXPECT_NEAR(static_cast<double>(robots[1]["time_in_mode_s"]["CollisionRecovery"]), 2.0, kExact);
  EXPECT_DOUBLE_EQ(static_cast<double>(robots[1]["time_in_mode_s"]["formation_SBC"]), 1.5);
  EXPECT_NEAR(static_cast<double>(fs["localizer"]["triangulation"]["time_s"]), 5.0, kExact);
  EXPECT_NEAR(static_cast<double>(fs["localizer"]["pairwise"]["range_error_mean_pct"]), 4.0, kExact);
  EXPECT_EQ(static_cast<int>(fs["leader_velocity"][0]["follower"]), 2);
  EXPECT_NEAR(static_cast<double>(fs["leader_velocity"][0]["v_error_mean_pct"]), 10.0, kExact);
  EXPECT_TRUE(fs["object"].empty());  // no object message exists
  fs.release();
  std::filesystem::remove(json);
}

TEST(RunMetrics, OptionsComeFromTheScenarioConfig) {
  const ReportOptions options =
      ReportOptionsFromConfig(config::LoadScenarioConfig(OMNIFORM_SOURCE_DIR "/configs/paper_switching.yaml"));
  EXPECT_EQ(options.scenario, "paper_switching");
  EXPECT_TRUE(options.obstacles_known);
  EXPECT_FALSE(options.obstacles.empty());
  EXPECT_EQ(options.footprints.size(), 3u);
  EXPECT_GT(options.d, 0.0);
}

TEST(RunMetrics, RejectsANegativeSettle) {
  ReportOptions options;
  options.settle = -1;
  EXPECT_THAT([&] { ComputeRunMetrics(RunLog{}, RunSeries{}, options); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("settle must be >= 0")));
}

}  // namespace
}  // namespace omniform::report
