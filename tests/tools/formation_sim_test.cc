// formation_sim --inproc on the paper's 3-robot scenario, end to end: the
// simulator renders every robot's omni image, each robot's agents see,
// estimate and control from it alone, over memq:// in lockstep.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <map>

#include "omniform/controllers/relative_state.h"
#include "omniform/messages/guarded_decode.h"
#include "omniform/messages/messages.h"
#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

using ::testing::HasSubstr;

const std::string kSim = std::string(OMNIFORM_BINARY_DIR) + "/formation_sim";
const std::string kConfig = std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml";

struct LoggedRun {
  std::map<int64_t, std::map<int, omniform_msgs::pose_truth_t>> truth;  // tick -> robot -> pose
  std::map<std::string, int> channels;
  std::map<int, std::vector<std::string>> modes;
  int commands = 0;
};

LoggedRun ReadLog(const std::string& path) {
  LoggedRun run;
  lcm::LogFile log(path, "r");
  EXPECT_TRUE(log.good()) << path;
  while (const lcm::LogEvent* event = log.readNextEvent()) {
    ++run.channels[event->channel];
    const auto size = static_cast<size_t>(event->datalen);
    omniform_msgs::pose_truth_t truth;
    omniform_msgs::mode_t mode;
    omniform_msgs::command_t command;
    if (messages::GuardedDecode(event->data, size, &truth) == messages::DecodeStatus::kOk) {
      run.truth[truth.tick][truth.robot] = truth;
    } else if (messages::GuardedDecode(event->data, size, &mode) == messages::DecodeStatus::kOk) {
      run.modes[mode.robot].push_back(mode.mode);
    } else if (messages::GuardedDecode(event->data, size, &command) == messages::DecodeStatus::kOk) {
      ++run.commands;
    }
  }
  return run;
}

controllers::Pose PoseOf(const omniform_msgs::pose_truth_t& t) { return {t.x, t.y, t.theta}; }

TEST(FormationSim, PaperScenarioHoldsTheTriangleFromVisionAlone) {
  const std::string log = MakeTempDir() + "/run.lcm";
  const ToolResult result = RunTool({kSim, "--inproc", kConfig, "--duration", "12", "--log", log}, -1, 0, 600);
  ASSERT_EQ(0, result.exit_code) << result.stderr_text;
  EXPECT_THAT(result.stderr_text, HasSubstr("stopped (finished) at t = 12.00 s: 240 ticks"));
  EXPECT_THAT(result.stderr_text, HasSubstr(" 0 missed commands"));
  EXPECT_THAT(result.stderr_text, HasSubstr(" 0 handler errors"));
  const LoggedRun run = ReadLog(log);
  for (const char* channel : {"SIM.CLOCK", "R1.IMAGE", "R2.DETECTIONS", "R3.LEADER_ESTIMATE", "R2.CMD", "R3.MODE",
                              "TEAM.FORMATION", "R1.POSE_TRUTH"}) {
    EXPECT_GT(run.channels.count(channel), 0u) << channel;
  }
  EXPECT_EQ(3 * 240, run.commands);  // one per robot per tick, ticks 0..239
  // R3 ends in S13S23C and R2 in SB12C, the triangle's control graph.
  ASSERT_FALSE(run.modes.at(3).empty());
  EXPECT_EQ("S13S23C", run.modes.at(3).back());
  EXPECT_EQ("SB12C", run.modes.at(2).back());
  // Over the last 4 s the triangle's separations stay within 10 % of the
  // desired ones (l12 = l13 = 0.915 m to P_j, l23 = 1.0 m): perception noise
  // and the 15-20 % corrupted frames make it wiggle, not drift.
  const double d = 0.1;
  double worst = 0.0;
  for (const auto& [tick, poses] : run.truth) {
    if (tick < 160 || poses.size() < 3) continue;
    const double l12 = controllers::SeparationBearingFromPoses(PoseOf(poses.at(1)), PoseOf(poses.at(2)), d).separation;
    const double l13 = controllers::SeparationBearingFromPoses(PoseOf(poses.at(1)), PoseOf(poses.at(3)), d).separation;
    const double l23 = controllers::SeparationBearingFromPoses(PoseOf(poses.at(2)), PoseOf(poses.at(3)), d).separation;
    worst = std::max({worst, std::abs(l12 - 0.9148) / 0.9148, std::abs(l13 - 0.9148) / 0.9148, std::abs(l23 - 1.0)});
  }
  EXPECT_LT(worst, 0.10);
}

TEST(FormationSim, WithoutDurationRunsTheConfigsDuration) {
  // paper_leader_following.yaml lasts 90 s; stop it early with SIGINT: the
  // run must have started (no argument error) and stop cleanly.
  const std::string config = std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_leader_following.yaml";
  const ToolResult result = RunTool({kSim, "--inproc", config, "--quiet"}, 1.5, SIGINT, 60);
  EXPECT_EQ(0, result.exit_code) << result.stderr_text;
  EXPECT_LT(result.seconds_after_signal, 2.0);
}

TEST(FormationSim, BadArgumentsExitTwo) {
  EXPECT_EQ(2, RunTool({kSim}).exit_code);
  EXPECT_EQ(2, RunTool({kSim, "/nonexistent.yaml", "--inproc"}).exit_code);
  EXPECT_EQ(2, RunTool({kSim, kConfig, "--inproc", "--duration", "-3"}).exit_code);
  EXPECT_EQ(2, RunTool({kSim, kConfig, "--inproc", "--duration", "0"}).exit_code);
  EXPECT_EQ(2, RunTool({kSim, kConfig, "--warp-speed"}).exit_code);
  EXPECT_EQ(0, RunTool({kSim, "--help"}).exit_code);
}

}  // namespace
}  // namespace omniform::testing
