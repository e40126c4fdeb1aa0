// The sweep's files and summary (sweep_results.h) from metrics JSON written by
// WriteMetricsJson: a follower's fault-aware keys and its leader-velocity
// errors reach the summary table, every run's success is listed, sweep.json
// keeps every key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core/persistence.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <string>

#include "omniform/report/run_metrics.h"
#include "omniform/report/sweep_results.h"
#include "report/strict_json.h"
#include "report_test_util.h"

namespace omniform::report {
namespace {

using ::testing::ContainsRegex;
using ::testing::HasSubstr;
using testing::TempPath;

/// A circle run's metrics JSON with R2 restrained in [8, 10) s and 50 % off
/// until `back` [s]; returns its path.
std::string MetricsJson(double back, const std::string& name) {
  testing::CircleRunSpec spec;
  spec.episodes = {};
  spec.separation_episodes = {{0.9, 8.0, back}};
  const std::string log_path = TempPath(name + ".lcm");
  testing::WriteCircleRun(log_path, spec);
  const RunLog log = ReadRunLog(log_path);
  std::filesystem::remove(log_path);
  ReportOptions options;
  config::FaultConfig fault;
  fault.robot = 2;
  fault.start = 8.0;
  fault.end = 10.0;
  options.faults = {fault};
  const std::string json = TempPath(name + ".json");
  EXPECT_TRUE(WriteMetricsJson(ComputeRunMetrics(log, BuildRunSeries(log, options.d), options), json));
  return json;
}

SweepResults TwoRuns() {
  SweepResults results;
  results.scenario = "circle";
  results.config = "circle.yaml";
  results.first_seed = 7;
  results.corruption = 0.4;
  for (const auto& [seed, back] : {std::pair<int, double>{7, 11.3}, std::pair<int, double>{8, 100.0}}) {
    SweepRun run;
    run.seed = seed;
    const std::string json = MetricsJson(back, "sweep_seed_" + std::to_string(seed));
    std::string error;
    run.ran = ReadRunMetrics(json, &run, &error);
    EXPECT_TRUE(run.ran) << error;
    std::filesystem::remove(json);
    results.runs.push_back(run);
  }
  SweepRun not_run;
  not_run.seed = 9;
  not_run.error = "formation_sim exited with 2";
  results.runs.push_back(not_run);
  return results;
}

TEST(SweepResults, AFollowerHasItsFaultAwareAndLeaderVelocityKeys) {
  const SweepResults results = TwoRuns();
  const auto& r2 = results.runs[0].followers.at(2);
  EXPECT_NEAR(r2.at("fault_recovery_s"), 1.3, 1e-9);
  EXPECT_EQ(r2.at("fault_recovered"), 1.0);
  EXPECT_EQ(r2.count("separation_tracking_error_nominal_mean_pct"), 1u);
  EXPECT_EQ(r2.count("bearing_tracking_error_nominal_mean_deg"), 1u);
  EXPECT_NEAR(r2.at("leader_velocity_v_error_nominal_mean_pct"), 10.0, 1e-9);
  EXPECT_NEAR(r2.at("leader_velocity_omega_error_mean_pct"), 10.0, 1e-9);
  EXPECT_EQ(r2.count("leader_velocity_follower"), 0u);
  EXPECT_EQ(results.runs[0].followers.count(1), 0u) << "the lead robot is no follower";
}

TEST(SweepResults, TheSummaryShowsTheNewKeysAndEveryRunsSuccess) {
  const std::string summary = SweepSummary(TwoRuns());
  for (const char* key : {"separation_tracking_error_nominal_mean_pct", "bearing_tracking_error_nominal_mean_deg",
                          "leader_velocity_v_error_nominal_mean_pct", "leader_velocity_omega_error_nominal_mean_pct"}) {
    EXPECT_THAT(summary, ContainsRegex(std::string("R2 +") + key + " +[0-9.]+ +[0-9.]+ +2\n")) << summary;
  }
  // Seed 7 back 1.3 s after, seed 8 never (9.95 s to the end): median 5.625, worst 9.95.
  EXPECT_THAT(summary, ContainsRegex("R2 +fault_recovery_s +5.625 +9.950 +2\n")) << summary;
  EXPECT_THAT(summary, ContainsRegex("R2 +fault_recovered +0.500 +0.000 +2\n")) << summary;
  EXPECT_THAT(summary, ContainsRegex("\n7 +1 +success\n")) << summary;
  EXPECT_THAT(summary, ContainsRegex("\n8 +0 +failed: .*R2 not back in formation after the restraint")) << summary;
  EXPECT_THAT(summary, ContainsRegex("\n9 +- +did not run: formation_sim exited with 2\n")) << summary;
  EXPECT_THAT(summary, HasSubstr("circle: 1 of 3 runs succeeded (33 %), 1 failed to run"));
}

TEST(SweepResults, SweepJsonKeepsEveryKeyAndTheCorruption) {
  const std::string path = TempPath("sweep.json");
  ASSERT_TRUE(WriteSweepJson(TwoRuns(), path));
  cv::FileStorage fs(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_DOUBLE_EQ(static_cast<double>(fs["corruption"]), 0.4);
  const cv::FileNode run = fs["runs"][1];
  for (const char* key : {"R2_separation_tracking_error_nominal_mean_pct", "R2_bearing_tracking_error_nominal_mean_deg",
                          "R2_fault_recovery_s", "leader_velocity_R2_v_error_nominal_mean_pct",
                          "leader_velocity_R2_omega_error_nominal_mean_pct", "R2_separation_estimate_error_mean_pct",
                          "success", "verdict"}) {
    EXPECT_FALSE(run[key].empty()) << key;
  }
  EXPECT_EQ(static_cast<int>(run["R2_fault_recovered"]), 0);
  fs.release();
  std::filesystem::remove(path);
}

TEST(SweepResults, SweepJsonIsStrictJsonWithBooleans) {
  SweepResults results = TwoRuns();
  results.runs[2].error = "formation_sim can't start: \"x\"\n\x01";
  const std::string path = TempPath("strict_sweep.json");
  ASSERT_TRUE(WriteSweepJson(results, path));
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  testing::JsonValue json;
  std::string error;
  ASSERT_TRUE(testing::ParseStrictJson(text, &json, &error)) << error << "\n" << text;
  using Type = testing::JsonValue::Type;
  const auto& runs = json.Find("runs")->items;
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0].Find("ran")->type, Type::kBool);
  EXPECT_TRUE(runs[0].Find("ran")->boolean);
  EXPECT_FALSE(runs[2].Find("ran")->boolean);
  EXPECT_EQ(runs[2].Find("error")->text, results.runs[2].error);
  EXPECT_EQ(runs[0].Find("success")->type, Type::kBool);
  EXPECT_TRUE(runs[0].Find("success")->boolean);  // seed 7 is back in formation
  EXPECT_EQ(runs[1].Find("R2_fault_recovered")->type, Type::kBool);
  EXPECT_FALSE(runs[1].Find("R2_fault_recovered")->boolean);
  EXPECT_TRUE(runs[0].Find("R2_mode_switches") == nullptr || runs[0].Find("R2_mode_switches")->IsInteger());
  EXPECT_TRUE(json.Find("runs_total")->IsInteger());
  EXPECT_EQ(json.Find("runs_total")->number, 3.0);
  std::filesystem::remove(path);
  // sweep.csv keeps a boolean a number: 1 or 0.
  const std::string csv_path = TempPath("strict_sweep.csv");
  ASSERT_TRUE(WriteSweepCsv(results, csv_path));
  std::ifstream csv(csv_path);
  std::string header, first;
  ASSERT_TRUE(std::getline(csv, header) && std::getline(csv, first));
  EXPECT_THAT(first, ::testing::StartsWith("7,1,"));
  std::filesystem::remove(csv_path);
}

}  // namespace
}  // namespace omniform::report
