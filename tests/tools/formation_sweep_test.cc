// formation_sweep and the formation_sim options it stands on (--metrics,
// --vary-start, --corruption), on short runs of the paper's scenarios.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <string>

#include "omniform/report/sweep_results.h"
#include "tools/logged_run.h"
#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

using ::testing::HasSubstr;

const std::string kSweep = std::string(OMNIFORM_BINARY_DIR) + "/formation_sweep";
const std::string kSim = std::string(OMNIFORM_BINARY_DIR) + "/formation_sim";
const std::string kReport = std::string(OMNIFORM_BINARY_DIR) + "/formation_report";
const std::string kConfig = std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_leader_following.yaml";
constexpr double kPi = 3.14159265358979323846;

/// A run's metrics JSON flattened (sweep_results.h), without the one number
/// that depends on the machine's load: the real-time factor.
std::map<std::string, std::string> MetricsOf(const std::string& path) {
  report::SweepRun run;
  std::string error;
  EXPECT_TRUE(report::ReadRunMetrics(path, &run, &error)) << error;
  std::map<std::string, std::string> values;
  for (const auto& [key, value] : run.values) {
    if (key == "real_time_factor") continue;
    values[key] = value.is_text ? value.text : std::to_string(value.number);
  }
  return values;
}

TEST(FormationSweep, ThreeSeedsWriteJsonCsvAndFigure) {
  const std::string out = MakeTempDir() + "/sweep";
  const ToolResult result =
      RunTool({kSweep, kConfig, "--seeds", "3", "--duration", "8", "--jobs", "2", "--out", out}, -1, 0, 240);
  ASSERT_EQ(0, result.exit_code) << result.stderr_text;
  EXPECT_THAT(result.stderr_text, HasSubstr("3/3 runs done"));

  cv::FileStorage fs(out + "/sweep.json", cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_EQ(static_cast<std::string>(fs["scenario"]), "paper_leader_following");
  ASSERT_EQ(fs["seeds"].size(), 3u);
  const cv::FileNode runs = fs["runs"];
  ASSERT_EQ(runs.size(), 3u);
  int successes = 0;
  for (int k = 0; k < 3; ++k) {
    const cv::FileNode run = runs[k];
    EXPECT_EQ(static_cast<int>(fs["seeds"][k]), k + 1);
    EXPECT_EQ(static_cast<int>(run["seed"]), k + 1);
    EXPECT_EQ(static_cast<int>(run["ran"]), 1);
    EXPECT_NEAR(static_cast<double>(run["duration_s"]), 8.0, 0.06);
    for (const char* key : {"success", "verdict", "collisions_robot_robot", "R2_final_separation_error_pct",
                            "R2_formation_held_fraction", "R2_planned_excursion_s", "R2_longest_recovery_s",
                            "R2_separation_tracking_error_mean_pct", "frames_rendered"}) {
      EXPECT_FALSE(run[key].empty()) << "seed " << k + 1 << " has no " << key;
    }
    EXPECT_TRUE(run["R1_final_separation_error_pct"].empty()) << "the lead robot is no follower";
    successes += static_cast<int>(run["success"]);
  }
  EXPECT_DOUBLE_EQ(static_cast<double>(fs["success_fraction"]), successes / 3.0);
  fs.release();

  std::ifstream csv(out + "/sweep.csv");
  std::string header, line;
  ASSERT_TRUE(std::getline(csv, header));
  EXPECT_THAT(header, HasSubstr("seed,ran,wall_s,error,"));
  EXPECT_THAT(header, HasSubstr("R2_final_separation_error_pct"));
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 3);

  const cv::Mat figure = cv::imread(out + "/sweep.png");
  EXPECT_FALSE(figure.empty());

  // The same seed again, alone: the same metrics (in-process lockstep is deterministic).
  const std::string again = MakeTempDir() + "/again";
  const ToolResult second =
      RunTool({kSweep, kConfig, "--seeds", "1", "--first-seed", "2", "--duration", "8", "--out", again}, -1, 0, 120);
  ASSERT_EQ(0, second.exit_code) << second.stderr_text;
  EXPECT_EQ(MetricsOf(out + "/runs/seed_2.json"), MetricsOf(again + "/runs/seed_2.json"));
  EXPECT_NE(MetricsOf(out + "/runs/seed_1.json"), MetricsOf(out + "/runs/seed_2.json"))
      << "different seeds, different noise";
  std::filesystem::remove_all(std::filesystem::path(out).parent_path());
  std::filesystem::remove_all(std::filesystem::path(again).parent_path());
}

TEST(FormationSweep, MetricsWithoutALogEqualTheReportOfTheLog) {
  const std::string dir = MakeTempDir();
  const ToolResult sim = RunTool({kSim, kConfig, "--inproc", "--quiet", "--duration", "6", "--seed", "3", "--metrics",
                                  dir + "/memory.json", "--log", dir + "/run.lcm"},
                                 -1, 0, 120);
  ASSERT_EQ(0, sim.exit_code) << sim.stderr_text;
  const ToolResult report = RunTool({kReport, dir + "/run.lcm", "--json", dir + "/log.json", "--quiet"}, -1, 0, 60);
  ASSERT_EQ(0, report.exit_code) << report.stderr_text;
  const auto from_memory = MetricsOf(dir + "/memory.json");
  EXPECT_EQ(from_memory, MetricsOf(dir + "/log.json"));
  EXPECT_EQ(from_memory.count("success"), 1u);
  std::filesystem::remove_all(dir);
}

/// The starts formation_sim printed for --vary-start, by robot: (x [m], y [m], θ [deg]).
std::map<int, std::array<double, 3>> PrintedStarts(const std::string& stderr_text) {
  std::map<int, std::array<double, 3>> starts;
  const std::regex pattern(R"(R(\d+) \((-?[0-9.]+) m, (-?[0-9.]+) m, (-?[0-9.]+) deg\))");
  for (auto it = std::sregex_iterator(stderr_text.begin(), stderr_text.end(), pattern); it != std::sregex_iterator();
       ++it) {
    starts[std::stoi((*it)[1])] = {std::stod((*it)[2]), std::stod((*it)[3]), std::stod((*it)[4])};
  }
  return starts;
}

TEST(FormationSweep, VaryStartDrawsStartsWithinTheBoundsFromTheSeed) {
  const std::string dir = MakeTempDir();
  const std::map<int, std::array<double, 3>> config = {{1, {0.0, 0.0, 0.0}}, {2, {-0.6, 0.0, 0.0}}};
  const std::array<double, 3> bounds = {0.3, 0.1, 20.0};
  std::map<int, std::map<int, std::array<double, 3>>> by_seed;
  // Trucks 0.1 m apart bumper to bumper (Figs. 16–17): offsets above
  // 0.1 m along x would overlap them; seeds 2, 6 and 7 draw such an offset first.
  for (const int seed : {1, 2, 1, 5, 6, 7, 8}) {
    const std::string log = dir + "/seed_" + std::to_string(seed) + ".lcm";
    const ToolResult result = RunTool({kSim, kConfig, "--inproc", "--duration", "0.5", "--seed", std::to_string(seed),
                                       "--vary-start", "0.3,0.1,20", "--log", log},
                                      -1, 0, 60);
    ASSERT_EQ(0, result.exit_code) << result.stderr_text;
    const auto starts = PrintedStarts(result.stderr_text);
    ASSERT_EQ(starts.size(), 2u) << result.stderr_text;
    if (by_seed.count(seed) != 0) {
      EXPECT_EQ(by_seed[seed], starts) << "seed " << seed << " drew other starts the second time";
    }
    by_seed[seed] = starts;
    const LoggedRun run = ReadLog(log);
    ASSERT_FALSE(run.truth.empty());
    const auto& first_tick = run.truth.begin()->second;
    for (const auto& [robot, start] : starts) {
      for (int k = 0; k < 3; ++k) {
        EXPECT_LE(std::abs(start[k] - config.at(robot)[k]), bounds[k]) << "R" << robot << " coordinate " << k;
      }
      // The run starts there: the first truth is within a tick's motion of it.
      const auto& truth = first_tick.at(robot);
      EXPECT_NEAR(truth.x, start[0], 0.03) << "R" << robot;
      EXPECT_NEAR(truth.y, start[1], 0.03) << "R" << robot;
      EXPECT_NEAR(truth.theta * 180.0 / kPi, start[2], 1.0) << "R" << robot;
      EXPECT_FALSE(truth.in_contact) << "R" << robot << " drawn onto another truck";
    }
  }
  EXPECT_NE(by_seed[1].at(2), by_seed[2].at(2)) << "the follower's start is drawn";
  // The leader keeps its start: it anchors its reference g(t).
  for (const int seed : {1, 2}) EXPECT_EQ(by_seed[seed].at(1), config.at(1)) << "seed " << seed;
  EXPECT_EQ(2, RunTool({kSim, kConfig, "--inproc", "--vary-start", "0.3,0.1"}).exit_code);
  EXPECT_EQ(2, RunTool({kSim, kConfig, "--inproc", "--vary-start", "0.3,-0.1,5"}).exit_code);
  std::filesystem::remove_all(dir);
}

/// frames_corrupted / frames_rendered of a run's metrics JSON; -1 without frames.
double CorruptedShare(const std::string& path) {
  report::SweepRun run;
  std::string error;
  EXPECT_TRUE(report::ReadRunMetrics(path, &run, &error)) << error;
  double rendered = 0.0, corrupted = -1.0;
  for (const auto& [key, value] : run.values) {
    if (key == "frames_rendered") rendered = value.number;
    if (key == "frames_corrupted") corrupted = value.number;
  }
  return rendered > 0 && corrupted >= 0 ? corrupted / rendered : -1.0;
}

TEST(FormationSweep, CorruptionOverridesTheConfigsFractionOfCorruptedFrames) {
  const std::string dir = MakeTempDir();
  // 3 robots for 6 s: 360 frames, of which 40 % ± 4 standard deviations are corrupted.
  const std::string switching = std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml";
  const ToolResult sim = RunTool({kSim, switching, "--inproc", "--quiet", "--duration", "6", "--corruption", "0.4",
                                  "--metrics", dir + "/run.json"},
                                 -1, 0, 120);
  ASSERT_EQ(0, sim.exit_code) << sim.stderr_text;
  const double share = CorruptedShare(dir + "/run.json");
  EXPECT_GE(share, 0.3);
  EXPECT_LE(share, 0.5);
  for (const char* bad : {"1.5", "-0.1", "abc", "0.4x", "nan", "inf"}) {
    const ToolResult result = RunTool({kSim, switching, "--inproc", "--corruption", bad});
    EXPECT_EQ(2, result.exit_code) << bad;
    EXPECT_THAT(result.stderr_text,
                HasSubstr(std::string("formation_sim: --corruption ") + bad + ": expected a fraction in [0, 1]"));
  }
  // formation_sweep hands it to every run: none of the config's 17.5 % is left.
  const std::string out = dir + "/sweep";
  const ToolResult sweep =
      RunTool({kSweep, kConfig, "--seeds", "1", "--duration", "3", "--corruption", "0", "--out", out}, -1, 0, 120);
  ASSERT_EQ(0, sweep.exit_code) << sweep.stderr_text;
  EXPECT_DOUBLE_EQ(CorruptedShare(out + "/runs/seed_1.json"), 0.0);
  cv::FileStorage fs(out + "/sweep.json", cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_DOUBLE_EQ(static_cast<double>(fs["corruption"]), 0.0);
  EXPECT_EQ(static_cast<int>(fs["runs"][0]["frames_corrupted"]), 0);
  fs.release();
  std::filesystem::remove_all(dir);
}

TEST(FormationSweep, BadArgumentsExitTwoWithAMessage) {
  const std::string out = MakeTempDir();
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {kConfig, "--seeds", "abc"},
           {kConfig, "--seeds", "0"},
           {kConfig, "--seeds", "2x"},
           {kConfig, "--seeds", "3", "--jobs", "-1"},
           {kConfig, "--seeds", "3", "--jobs", "0"},
           {kConfig, "--seeds", "3", "--first-seed", "-2"},
           {kConfig, "--seeds", "3", "--duration", "0"},
           {kConfig, "--seeds", "3", "--timeout", "abc"},
           {kConfig, "--seeds", "3", "--frames", "png"},
           {kConfig, "--seeds", "3", "--vary-start", "1,2"},
           {kConfig, "--seeds", "3", "--corruption", "1.5"},
           {kConfig, "--seeds", "3", "--corruption", "-0.2"},
           {kConfig, "--seeds", "3", "--corruption", "0.2x"},
           {kConfig, "extra.yaml", "--seeds", "3"},
           {kConfig},
           {"--seeds", "3"},
           {"/nonexistent.yaml", "--seeds", "3"},
           {kConfig, "--seeds", "3", "--warp-speed"},
       }) {
    std::vector<std::string> command = {kSweep};
    command.insert(command.end(), args.begin(), args.end());
    command.insert(command.end(), {"--out", out + "/never"});
    const ToolResult result = RunTool(command);
    std::string shown;
    for (const auto& a : args) shown += a + " ";
    EXPECT_EQ(2, result.exit_code) << shown << result.stderr_text;
    EXPECT_FALSE(result.stderr_text.empty()) << shown;
    if (args.size() > 1 && args[0] == kConfig && args.back() != "--warp-speed") {
      EXPECT_THAT(result.stderr_text, HasSubstr("formation_sweep: ")) << shown;
    }
  }
  EXPECT_FALSE(std::filesystem::exists(out + "/never")) << "nothing runs on bad arguments";
  EXPECT_EQ(0, RunTool({kSweep, "--help"}).exit_code);
  std::filesystem::remove_all(out);
}

TEST(FormationSweep, ARunThatOverrunsItsTimeoutIsKilledAndCountsAsFailedToRun) {
  const std::string out = MakeTempDir() + "/timeout";
  // 60 simulated seconds cannot finish in 0.5 s of wall time.
  const ToolResult result =
      RunTool({kSweep, kConfig, "--seeds", "1", "--duration", "60", "--timeout", "0.5", "--out", out}, -1, 0, 60);
  EXPECT_EQ(1, result.exit_code) << result.stderr_text;
  cv::FileStorage fs(out + "/sweep.json", cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_EQ(static_cast<int>(fs["runs"][0]["ran"]), 0);
  EXPECT_THAT(static_cast<std::string>(fs["runs"][0]["error"]), HasSubstr("--timeout"));
  EXPECT_EQ(static_cast<int>(fs["runs_failed_to_run"]), 1);
  EXPECT_DOUBLE_EQ(static_cast<double>(fs["success_fraction"]), 0.0);
  fs.release();
  std::filesystem::remove_all(std::filesystem::path(out).parent_path());
}

}  // namespace
}  // namespace omniform::testing
