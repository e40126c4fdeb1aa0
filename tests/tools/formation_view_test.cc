// formation_view's and formation_sim --view's arguments, without a display
// (docs/DESIGN.md "Contract of the tools": exit 2 for bad arguments).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

using ::testing::HasSubstr;

const std::string kBin = std::string(OMNIFORM_BINARY_DIR);
const std::string kSim = kBin + "/formation_sim";
const std::string kView = kBin + "/formation_view";
const std::string kConfig = std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_leader_following.yaml";

/// No display for the children (highgui would stop a process without one).
class NoDisplay : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* variable : {"DISPLAY", "WAYLAND_DISPLAY", "QT_QPA_PLATFORM"}) unsetenv(variable);
  }
};

TEST_F(NoDisplay, FormationViewRefusesMemqAndNeedsADisplayOrASnapshot) {
  ToolResult result = RunTool({kView});
  EXPECT_EQ(2, result.exit_code);
  EXPECT_THAT(result.stderr_text, HasSubstr("memq:// reaches no other process"));
  EXPECT_THAT(result.stderr_text, HasSubstr("formation_sim --inproc --view"));
  result = RunTool({kView, "--lcm-url", "memq://"});
  EXPECT_EQ(2, result.exit_code);
  result = RunTool({kView, "--lcm-url", "file:///dev/null?mode=r"});
  EXPECT_EQ(2, result.exit_code);
  EXPECT_THAT(result.stderr_text, HasSubstr("no display"));
  result = RunTool({kView, "--lcm-url", "file:///dev/null?mode=r", "--view-snapshot", "/tmp/x.png", "--scale", "9"});
  EXPECT_EQ(2, result.exit_code);
  EXPECT_THAT(result.stderr_text, HasSubstr("--scale 9"));
  result = RunTool({kView, "--lcm-url", "file:///dev/null?mode=r", "--view-snapshot", "/nonexistent/dir/v.png"});
  EXPECT_EQ(2, result.exit_code);
  EXPECT_THAT(result.stderr_text, HasSubstr("/nonexistent/dir/v.png: cannot be written"));
}

TEST_F(NoDisplay, SimViewWithoutADisplayNeedsASnapshotAndDrawsIt) {
  ToolResult result = RunTool({kSim, kConfig, "--inproc", "--view", "--duration", "1"});
  EXPECT_EQ(2, result.exit_code);
  EXPECT_THAT(result.stderr_text, HasSubstr("--view: no display"));
  const std::string snapshot = MakeTempDir() + "/view.png";
  result = RunTool({kSim, kConfig, "--inproc", "--view", "--view-snapshot", snapshot, "--duration", "2"}, -1, 0, 120);
  ASSERT_EQ(0, result.exit_code) << result.stderr_text;
  EXPECT_THAT(result.stderr_text, HasSubstr("live view: "));
  const cv::Mat image = cv::imread(snapshot, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(cv::Size(1040, 720), image.size());
  std::remove(snapshot.c_str());
}

}  // namespace
}  // namespace omniform::testing
