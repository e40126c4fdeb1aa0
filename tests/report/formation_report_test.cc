// formation_report as users run it: --help, outputs, and its exit codes on
// good, damaged, missing and foreign logs and bad arguments; the config taken
// from the log's SIM.RUN_INFO; the video.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core/persistence.hpp>
#include <opencv2/videoio.hpp>

#include <filesystem>
#include <fstream>

#include "report_test_util.h"
#include "tools/tool_runner.h"

namespace omniform::report {
namespace {

using ::testing::HasSubstr;
using testing::RunTool;

const std::string kTool = OMNIFORM_BINARY_DIR "/formation_report";

class FormationReportTool : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir();
    log_ = dir_ + "/run.lcm";
    testing::WriteCircleRun(log_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string dir_, log_;
};

TEST_F(FormationReportTool, HelpExitsZero) {
  EXPECT_EQ(RunTool({kTool, "--help"}).exit_code, 0);
}

TEST_F(FormationReportTool, AWholeLogGivesJsonCsvAndPlotsAndExitsZero) {
  const auto result = RunTool({kTool, log_, "--json", dir_ + "/m.json", "--csv", dir_ + "/csv", "--plots",
                               dir_ + "/plots", "--settle", "5", "--quiet"});
  ASSERT_EQ(result.exit_code, 0) << result.stderr_text;
  cv::FileStorage fs(dir_ + "/m.json", cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_EQ(static_cast<std::string>(fs["scenario"]), "run");  // the log's name without a config
  EXPECT_NEAR(static_cast<double>(fs["robots"][1]["separation_estimate_error_mean_pct"]), 5.0, 1e-9);
  EXPECT_TRUE(std::filesystem::file_size(dir_ + "/csv/robot_1.csv") > 0);
  EXPECT_TRUE(std::filesystem::file_size(dir_ + "/csv/robot_2.csv") > 0);
  EXPECT_TRUE(std::filesystem::file_size(dir_ + "/plots/trajectories.png") > 0);
  EXPECT_TRUE(std::filesystem::file_size(dir_ + "/plots/mode_timeline.png") > 0);
}

TEST_F(FormationReportTool, SettleOptionChangesTheMeans) {
  testing::CircleRunSpec spec;
  spec.early_follower_l = 1.2;  // 100 % off for t < 5 s
  testing::WriteCircleRun(log_, spec);
  ASSERT_EQ(RunTool({kTool, log_, "--json", dir_ + "/m.json", "--settle", "0", "--quiet"}).exit_code, 0);
  cv::FileStorage fs(dir_ + "/m.json", cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  EXPECT_NEAR(static_cast<double>(fs["robots"][1]["separation_tracking_error_mean_pct"]), 25.0, 1e-6);
}

TEST_F(FormationReportTool, ATruncatedLogIsReportedAsFarAsItGoesAndExitsOne) {
  std::filesystem::resize_file(log_, std::filesystem::file_size(log_) - 7);
  const auto result = RunTool({kTool, log_, "--json", dir_ + "/m.json", "--quiet"});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.stderr_text, HasSubstr(log_ + " is damaged"));
  EXPECT_THAT(result.stderr_text, HasSubstr("truncated at byte"));
  cv::FileStorage fs(dir_ + "/m.json", cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_EQ(fs["robots"].size(), 2u);
}

TEST_F(FormationReportTool, ACorruptLogNeverCrashesAndExitsOne) {
  // Garbage over a stretch in the middle of the file.
  {
    std::fstream file(log_, std::ios::in | std::ios::out | std::ios::binary);
    file.seekp(static_cast<std::streamoff>(std::filesystem::file_size(log_) / 2));
    const std::string garbage(5000, '\xff');
    file.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  const auto result = RunTool({kTool, log_, "--json", dir_ + "/m.json", "--plots", dir_ + "/p", "--quiet"});
  EXPECT_EQ(result.exit_code, 1) << result.stderr_text;
  EXPECT_EQ(result.term_signal, 0);
  EXPECT_THAT(result.stderr_text, HasSubstr("corrupt at byte"));
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/m.json"));
}

TEST_F(FormationReportTool, MissingOrForeignLogAndBadArgumentsExitTwoNamingTheCulprit) {
  const auto missing = RunTool({kTool, dir_ + "/nope.lcm"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_THAT(missing.stderr_text, HasSubstr(dir_ + "/nope.lcm: no such file"));
  std::ofstream(dir_ + "/text.lcm") << "hello\n";
  const auto foreign = RunTool({kTool, dir_ + "/text.lcm"});
  EXPECT_EQ(foreign.exit_code, 2);
  EXPECT_THAT(foreign.stderr_text, HasSubstr(dir_ + "/text.lcm: not an LCM log"));
  EXPECT_EQ(RunTool({kTool}).exit_code, 2);
  const auto settle = RunTool({kTool, log_, "--settle", "-1"});
  EXPECT_EQ(settle.exit_code, 2);
  EXPECT_THAT(settle.stderr_text, HasSubstr("--settle -1"));
  EXPECT_EQ(RunTool({kTool, log_, "--frobnicate"}).exit_code, 2);
  const auto config = RunTool({kTool, log_, "--config", dir_ + "/missing.yaml"});
  EXPECT_EQ(config.exit_code, 2);
  EXPECT_THAT(config.stderr_text, HasSubstr("missing.yaml"));
}

/// Reads the JSON the tool wrote.
cv::FileStorage Json(const std::string& path) {
  return cv::FileStorage(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
}

/// (frames read, frame size) of a video file.
std::pair<int, cv::Size> VideoFrames(const std::string& path) {
  cv::VideoCapture capture(path);
  int count = 0;
  cv::Size size;
  cv::Mat frame;
  while (capture.read(frame)) {
    ++count;
    size = frame.size();
  }
  return {count, size};
}

TEST_F(FormationReportTool, WithoutConfigOptionTheConfigComesFromRunInfo) {
  testing::LineRunSpec spec;
  spec.run_info_config = testing::LineRunConfigYaml("pushed_box");
  testing::WriteLineRun(log_, spec);
  const auto result = RunTool({kTool, log_, "--json", dir_ + "/m.json", "--quiet"});
  ASSERT_EQ(result.exit_code, 0) << result.stderr_text;
  cv::FileStorage fs = Json(dir_ + "/m.json");
  EXPECT_EQ(static_cast<std::string>(fs["scenario"]), "pushed_box");  // the config's name, not the log's
  // The hand-computed figures of ObjectMetrics (object_and_frame_metrics_test.cc):
  // the path and report.settle_s 5 come from the logged config.
  EXPECT_NEAR(static_cast<double>(fs["object"]["path_error_max_m"]), 0.1, 1e-9);
  EXPECT_NEAR(static_cast<double>(fs["object"]["contact_fraction"]), 2.0 / 3.0, 1e-9);
}

TEST_F(FormationReportTool, ConfigOptionOverridesRunInfo) {
  testing::LineRunSpec spec;
  spec.run_info_config = testing::LineRunConfigYaml("pushed_box");
  testing::WriteLineRun(log_, spec);
  std::ofstream(dir_ + "/shifted.yaml") << testing::LineRunConfigYaml("shifted", 1.0, 0.3);
  const auto result = RunTool({kTool, log_, "--json", dir_ + "/m.json", "--config", dir_ + "/shifted.yaml", "--quiet"});
  ASSERT_EQ(result.exit_code, 0) << result.stderr_text;
  cv::FileStorage fs = Json(dir_ + "/m.json");
  EXPECT_EQ(static_cast<std::string>(fs["scenario"]), "shifted");
  EXPECT_NEAR(static_cast<double>(fs["object"]["path_error_max_m"]), 0.3, 1e-9);  // the box was set 0.3 m aside
}

TEST_F(FormationReportTool, AnObjectMetricWithoutAnyConfigIsAClearErrorAndTheRestIsReported) {
  testing::WriteLineRun(log_);  // a box, but no SIM.RUN_INFO
  const auto result = RunTool({kTool, log_, "--json", dir_ + "/m.json", "--settle", "5", "--quiet"});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.stderr_text, HasSubstr("object.path_error_max_m needs the run's config"));
  EXPECT_THAT(result.stderr_text, HasSubstr("give --config YAML"));
  EXPECT_THAT(result.stderr_text, HasSubstr(log_ + " has no usable SIM.RUN_INFO"));
  cv::FileStorage fs = Json(dir_ + "/m.json");
  EXPECT_TRUE(fs["object"]["path_error_max_m"].empty());
  EXPECT_NEAR(static_cast<double>(fs["object"]["contact_fraction"]), 2.0 / 3.0, 1e-9);  // needs no config
}

TEST_F(FormationReportTool, ALoggedConfigThatDoesNotLoadIsNamedAndExitsOne) {
  testing::LineRunSpec spec;
  spec.box = false;
  spec.run_info_config = "%YAML:1.0\n---\nname: broken\nrobots: 3\n";
  testing::WriteLineRun(log_, spec);
  const auto result = RunTool({kTool, log_, "--json", dir_ + "/m.json", "--quiet"});
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_THAT(result.stderr_text, HasSubstr("the config logged on SIM.RUN_INFO does not load"));
  EXPECT_THAT(result.stderr_text, HasSubstr(log_ + ":SIM.RUN_INFO"));
  EXPECT_EQ(static_cast<std::string>(Json(dir_ + "/m.json")["scenario"]), "run");
}

TEST_F(FormationReportTool, VideoIsWrittenAtTheChosenRateAndScale) {
  testing::LineRunSpec spec;
  spec.duration = 2.0;  // 40 ticks
  spec.robots = 2;
  spec.box = false;
  spec.frames = {testing::LineFrames::kYuyv, testing::LineFrames::kYuyv};
  testing::WriteLineRun(log_, spec);
  const auto result = RunTool({kTool, log_, "--video", dir_ + "/run.avi", "--video-every", "2", "--video-scale",
                               "0.5", "--quiet"}, -1, 0, 120);
  ASSERT_EQ(result.exit_code, 0) << result.stderr_text;
  const auto [count, size] = VideoFrames(dir_ + "/run.avi");
  EXPECT_EQ(count, 20);
  EXPECT_EQ(size, cv::Size(520, 360));
}

TEST_F(FormationReportTool, CorruptJpegFramesDoNotCrashTheVideo) {
  testing::LineRunSpec spec;
  spec.duration = 1.0;
  spec.robots = 2;
  spec.box = false;
  spec.frames = {testing::LineFrames::kTruncatedJpeg, testing::LineFrames::kBadJpeg};
  testing::WriteLineRun(log_, spec);
  const auto result = RunTool({kTool, log_, "--video", dir_ + "/run.avi", "--video-scale", "0.5", "--quiet"}, -1, 0, 120);
  EXPECT_EQ(result.term_signal, 0);
  EXPECT_EQ(result.exit_code, 0) << result.stderr_text;
  EXPECT_EQ(VideoFrames(dir_ + "/run.avi").first, 20);
}

TEST_F(FormationReportTool, ATruncatedLogWithVideoExitsOneAndWritesWhatItCould) {
  testing::LineRunSpec spec;
  spec.duration = 2.0;
  spec.robots = 2;
  spec.box = false;
  spec.frames = {testing::LineFrames::kYuyv, testing::LineFrames::kYuyv};
  testing::WriteLineRun(log_, spec);
  std::filesystem::resize_file(log_, std::filesystem::file_size(log_) / 2 + 1000);  // inside an event
  const auto result = RunTool({kTool, log_, "--json", dir_ + "/m.json", "--video", dir_ + "/run.avi",
                               "--video-scale", "0.5", "--quiet"}, -1, 0, 120);
  EXPECT_EQ(result.exit_code, 1);
  EXPECT_EQ(result.term_signal, 0);
  EXPECT_THAT(result.stderr_text, HasSubstr(log_ + " is damaged"));
  const int frames = VideoFrames(dir_ + "/run.avi").first;
  // Ticks are events of equal sizes: 20 whole ones, and the next tick's first
  // POSE_TRUTH may be whole too (it precedes the frames): 20 or 21 ticks.
  EXPECT_GE(frames, 20);
  EXPECT_LE(frames, 21);
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/m.json"));
}

TEST_F(FormationReportTool, BadVideoOptionsExitTwoNamingTheOption) {
  const auto mp4 = RunTool({kTool, log_, "--video", dir_ + "/run.mp4"});
  EXPECT_EQ(mp4.exit_code, 2);
  EXPECT_THAT(mp4.stderr_text, HasSubstr("--video " + dir_ + "/run.mp4: expected a .avi file"));
  for (const auto& [option, value] : std::vector<std::pair<std::string, std::string>>{
           {"--video-every", "0"}, {"--video-every", "1.5"}, {"--video-scale", "9"}, {"--video-fps", "-1"}}) {
    const auto result = RunTool({kTool, log_, "--video", dir_ + "/run.avi", option, value});
    EXPECT_EQ(result.exit_code, 2) << option << " " << value;
    EXPECT_THAT(result.stderr_text, HasSubstr(option)) << option << " " << value;
  }
}

}  // namespace
}  // namespace omniform::report
