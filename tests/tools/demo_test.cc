// tools/demo, the README's first command, end to end on a short run: it
// must leave every output it promises (log, metrics, summary table, CSVs,
// figures, video) and the run must be the paper's scenario kept safely.
// The build tree is given (OMNIFORM_DEMO_SETUP=0: no apt-get, no rebuild).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::string kSource = OMNIFORM_SOURCE_DIR;
const std::string kBinary = OMNIFORM_BINARY_DIR;

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(Demo, LeavesEveryOutputOfAShortRun) {
  const std::string out = MakeTempDir();
  const std::string command = "OMNIFORM_DEMO_SETUP=0 BUILD_DIR='" + kBinary + "' DEMO_OUT='" + out +
                              "' DEMO_DURATION=12 exec '" + kSource + "/tools/demo' 1>&2";
  const ToolResult result = RunTool({"/bin/bash", "-c", command}, -1, 0, 600);
  ASSERT_EQ(0, result.exit_code) << result.stderr_text;
  // The simulation: 240 ticks, every command in time, nothing thrown.
  EXPECT_THAT(result.stderr_text, HasSubstr("stopped (finished) at t = 12.00 s: 240 ticks"));
  EXPECT_THAT(result.stderr_text, HasSubstr(" 0 missed commands"));
  EXPECT_THAT(result.stderr_text, HasSubstr(" 0 handler errors"));
  // The summary table: one row per robot, and where everything went.
  const std::string summary = ReadText(out + "/summary.txt");
  for (const char* row : {"\nR1 ", "\nR2 ", "\nR3 ", "l track [%]", "demo: done in "}) {
    EXPECT_THAT(summary, HasSubstr(row)) << summary;
  }
  // The metrics of the DESIGN.md contract, read back.
  cv::FileStorage metrics(out + "/metrics.json", cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  ASSERT_TRUE(metrics.isOpened());
  EXPECT_EQ("paper_switching", static_cast<std::string>(metrics["scenario"]));
  EXPECT_NEAR(12.0, static_cast<double>(metrics["duration_s"]), 0.051);
  EXPECT_GT(static_cast<double>(metrics["real_time_factor"]), 0.0);
  EXPECT_EQ(0, static_cast<int>(metrics["collisions"]["robot_robot"]));
  EXPECT_EQ(0, static_cast<int>(metrics["collisions"]["robot_obstacle"]));
  EXPECT_EQ(720, static_cast<int>(metrics["frames"]["rendered"]));
  ASSERT_EQ(3u, metrics["robots"].size());
  // Long enough past report.settle_s (5 s) for the accuracy metrics to
  // exist: the triangle held from vision alone (R2 SB12C, R3 S13S23C; the
  // box is met only at t ≈ 25 s), and the run's verdict.
  EXPECT_EQ(1, static_cast<int>(metrics["success"])) << static_cast<std::string>(metrics["verdict"]);
  for (int index : {1, 2}) {
    const cv::FileNode robot = metrics["robots"][index];
    ASSERT_FALSE(robot["separation_tracking_error_mean_pct"].empty()) << "R" << index + 1;
    EXPECT_LT(static_cast<double>(robot["separation_tracking_error_mean_pct"]), index == 1 ? 2.0 : 5.0) << "R" << index + 1;
    EXPECT_LT(static_cast<double>(robot["separation_estimate_error_mean_pct"]), 2.0) << "R" << index + 1;
    EXPECT_LT(static_cast<double>(robot["final_separation_error_pct"]), 5.0) << "R" << index + 1;
    EXPECT_GE(static_cast<double>(robot["formation_held_fraction"]), 0.9) << "R" << index + 1;
  }
  EXPECT_LT(static_cast<double>(metrics["robots"][1]["bearing_tracking_error_mean_deg"]), 4.0);
  // Log, CSVs, figures and video exist and are what they say they are.
  // The log keeps the frames JPEG-encoded by default (DEMO_LOG_FRAMES):
  // 240 ticks of three frames, 614 KB raw, about 70 KB as JPEG, every one
  // encoded (none logged raw because the encoders were behind), less those
  // the analog link dropped (about 3.5 %).
  EXPECT_THAT(result.stderr_text, HasSubstr("frames JPEG-encoded (quality 90), 0 logged raw"));
  EXPECT_LT(fs::file_size(out + "/run.lcm"), 240 * 3 * 614400 / 5);
  EXPECT_GT(fs::file_size(out + "/run.lcm"), 0.9 * 240 * 3 * 20000);
  EXPECT_THAT(summary, HasSubstr("frames jpeg;"));
  for (int r = 1; r <= 3; ++r) {
    const std::string csv = ReadText(out + "/robot_" + std::to_string(r) + ".csv");
    EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 240) << "robot_" << r << ".csv";
  }
  for (const char* figure : {"trajectories.png", "mode_timeline.png", "separation_1_2.png", "leader_velocity_1_2.png",
                             "separation_bearing_1_2.png"}) {
    const cv::Mat image = cv::imread(out + "/" + figure);
    EXPECT_FALSE(image.empty()) << figure;
  }
  cv::VideoCapture video(out + "/run.avi");
  ASSERT_TRUE(video.isOpened());
  EXPECT_GE(video.get(cv::CAP_PROP_FRAME_COUNT), 119.0);  // every 2nd of 240 ticks
  fs::remove_all(out);
}

}  // namespace
}  // namespace omniform::testing
