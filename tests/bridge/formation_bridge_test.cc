// formation_bridge as a process: exit codes, a video file to its end, SIGINT;
// the truck is a fake on a pty, the LCM URL memq://.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/videoio.hpp>

#include <csignal>
#include <filesystem>
#include <string>

#include "agents/test_util.h"
#include "bridge/fake_truck.h"
#include "tools/tool_runner.h"

namespace omniform::bridge {
namespace {

using ::testing::HasSubstr;
using omniform::testing::RunTool;

const std::string kTool = std::string(OMNIFORM_BINARY_DIR) + "/formation_bridge";
const std::string kConfig = std::string(OMNIFORM_SOURCE_DIR) + "/configs/clodbuster_bridge.yaml";

// `count` black 640 x 480 frames (the band outside the mirror is black) at `fps`.
std::string WriteVideo(const std::string& name, int count, double fps) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("omniform_bridge_tool_" + std::to_string(::getpid()) + name)).string();
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, {640, 480});
  for (int i = 0; i < count; ++i) writer.write(cv::Mat(480, 640, CV_8UC3, cv::Scalar(0, 0, 0)));
  return path;
}

TEST(FormationBridgeTool, BadArgumentsExitWithTwo) {
  // Every run names memq://: none may rely on the order of the argument
  // checks to stay off the host's network (the bridge's default is udpm://).
  const auto no_robot = RunTool({kTool, "--lcm-url", "memq://", kConfig});
  EXPECT_EQ(no_robot.exit_code, 2);
  EXPECT_THAT(no_robot.stderr_text, HasSubstr("--robot I is required"));
  const auto bad_robot = RunTool({kTool, "--robot", "5", "--lcm-url", "memq://", kConfig});
  EXPECT_EQ(bad_robot.exit_code, 2);
  EXPECT_THAT(bad_robot.stderr_text, HasSubstr("has robots 1..2"));
  const auto bad_baud = RunTool({kTool, "--robot", "2", "--baud", "12345", "--lcm-url", "memq://", kConfig});
  EXPECT_EQ(bad_baud.exit_code, 2);
  EXPECT_THAT(bad_baud.stderr_text, HasSubstr("--baud 12345: expected a standard baud rate"));
  const auto no_video =
      RunTool({kTool, "--robot", "2", "--video", "/nonexistent/video.avi", "--lcm-url", "memq://", kConfig});
  EXPECT_EQ(no_video.exit_code, 2);
  EXPECT_THAT(no_video.stderr_text, HasSubstr("video source '/nonexistent/video.avi': no such file or device"));
  EXPECT_EQ(RunTool({kTool, "--help"}).exit_code, 0);
}

TEST(FormationBridgeTool, AVideoFileToItsEndThenAStopFrameAndExitZero) {
  const std::string video = WriteVideo("end.avi", 20, 40);  // 0.5 s at its own 40 Hz
  testing::FakeTruck truck;
  const auto result = RunTool(
      {kTool, "--robot", "2", "--video", video, "--serial", truck.path(), "--lcm-url", "memq://", kConfig});
  EXPECT_EQ(result.exit_code, 0) << result.stderr_text;
  EXPECT_THAT(result.stderr_text, HasSubstr("ended after 20 frames"));
  EXPECT_THAT(result.stderr_text, HasSubstr("stopped (end of the video file)"));
  EXPECT_THAT(result.stderr_text, HasSubstr("R2 frames 20 published"));
  const auto frames = truck.frames();
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.back().command.flags & (kFlagStop | kFlagShutdown), kFlagStop | kFlagShutdown);
  EXPECT_EQ(frames.back().command.throttle, 0);
  std::filesystem::remove(video);
}

TEST(FormationBridgeTool, SigintStopsTheTruckAndExitsZero) {
  const std::string video = WriteVideo("loop.avi", 10, 20);
  testing::FakeTruck truck;
  // SIGINT once the bridge is running (its first frame reached the truck):
  // before main() blocks the signal it would simply kill the process, and
  // start-up takes seconds on a loaded machine under ASan.
  const std::vector<std::string> args = {kTool,         "--robot",   "2",         "--video", video, "--loop",
                                         "--serial",    truck.path(), "--lcm-url", "memq://", kConfig};
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ), 0);
  const bool running = omniform::testing::WaitFor([&] { return truck.frame_count() >= 1; }, 120);
  kill(pid, running ? SIGINT : SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(running);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const auto frames = truck.frames();
  EXPECT_EQ(frames.back().command.flags & (kFlagStop | kFlagShutdown), kFlagStop | kFlagShutdown);
  std::filesystem::remove(video);
}

}  // namespace
}  // namespace omniform::bridge
