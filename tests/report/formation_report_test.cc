// formation_report as users run it: --help, outputs, and its exit codes on
// good, damaged, missing and foreign logs and bad arguments.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core/persistence.hpp>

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

}  // namespace
}  // namespace omniform::report
