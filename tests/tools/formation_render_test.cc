// formation_render writes the clean and corrupted views of each robot.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

const std::string kRender = std::string(OMNIFORM_BINARY_DIR) + "/formation_render";
const std::string kConfig = std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml";

TEST(FormationRender, WritesCleanAndCorruptedViews) {
  const std::string dir = MakeTempDir();
  const ToolResult result = RunTool({kRender, kConfig, "--robot", "3", "--out", dir});
  ASSERT_EQ(0, result.exit_code) << result.stderr_text;
  for (const char* name : {"clean", "noisy", "tearing", "snow", "color_bleeding", "lost_sync"}) {
    const cv::Mat image = cv::imread(dir + "/robot_3_" + name + ".png");
    ASSERT_FALSE(image.empty()) << name;
    EXPECT_EQ(640, image.cols);
    EXPECT_EQ(480, image.rows);
  }
  EXPECT_TRUE(cv::imread(dir + "/robot_1_clean.png").empty());  // only the robot asked for
}

TEST(FormationRender, BadArgumentsExitTwo) {
  EXPECT_EQ(2, RunTool({kRender}).exit_code);
  EXPECT_EQ(2, RunTool({kRender, kConfig, "--robot", "9"}).exit_code);
  EXPECT_EQ(2, RunTool({kRender, "/nonexistent.yaml"}).exit_code);
}

}  // namespace
}  // namespace omniform::testing
