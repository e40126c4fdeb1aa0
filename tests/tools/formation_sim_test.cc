// formation_sim --inproc on the paper's 3-robot scenario, end to end: the
// simulator renders every robot's omni image, each robot's agents see,
// estimate and control from it alone, over memq:// in lockstep.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <cmath>
#include <map>

#include "tools/logged_run.h"
#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

using ::testing::HasSubstr;

const std::string kSim = std::string(OMNIFORM_BINARY_DIR) + "/formation_sim";
// Wall-time bounds are the product build's; ThreadSanitizer runs the same
// process (renderer, vision, every agent) several times slower.
#if defined(__SANITIZE_THREAD__)
constexpr double kSanitizerSlowdown = 3.0;
#else
constexpr double kSanitizerSlowdown = 1.0;
#endif
const std::string kConfig = std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml";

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
  // The summary counts every mode change but each robot's initial mode.
  size_t switches = 0;
  for (const auto& [robot, modes] : run.modes) switches += modes.size() - 1;
  EXPECT_THAT(result.stderr_text, HasSubstr(" " + std::to_string(switches) + " mode switches"));
  // R3 ends in S13S23C and R2 in SB12C, the triangle's control graph.
  ASSERT_FALSE(run.modes.at(3).empty());
  EXPECT_EQ("S13S23C", run.modes.at(3).back());
  EXPECT_EQ("SB12C", run.modes.at(2).back());
  // Over the last 4 s the triangle's separations stay within 10 % of the
  // desired ones: perception noise and the 15-20 % corrupted frames make it
  // wiggle, not drift.
  EXPECT_LT(WorstTriangleError(run, 160), 0.10);
  EXPECT_EQ(0, ContactTicks(run)) << "ticks with a truck touching something";
}

TEST(FormationSim, WithoutDurationRunsTheConfigsDuration) {
  // paper_leader_following.yaml lasts 90 s; stop it early with SIGINT: the
  // run must have started (no argument error) and stop cleanly.
  const std::string config = std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_leader_following.yaml";
  const ToolResult result = RunTool({kSim, "--inproc", config, "--quiet"}, 1.5, SIGINT, 60);
  EXPECT_EQ(0, result.exit_code) << result.stderr_text;
  EXPECT_LT(result.seconds_after_signal, 2.0 * kSanitizerSlowdown);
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
