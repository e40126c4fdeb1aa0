// formation_sim --inproc on the paper's 3-robot scenario, end to end: the
// simulator renders every robot's omni image, each robot's agents see,
// estimate and control from it alone, over memq:// in lockstep.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <opencv2/core/persistence.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <utility>
#include <vector>

#include "tools/logged_run.h"
#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

using ::testing::HasSubstr;

const std::string kSim = std::string(OMNIFORM_BINARY_DIR) + "/formation_sim";
// Wall-time bounds are the product build's; ThreadSanitizer and
// AddressSanitizer run the same process (renderer, vision, every agent)
// several times slower.
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
constexpr double kSanitizerSlowdown = 3.0;
#else
constexpr double kSanitizerSlowdown = 1.0;
#endif
const std::string kConfig = std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml";

TEST(FormationSim, PaperScenarioHoldsTheTriangleFromVisionAlonePastTheBox) {
  // 40 s: R3 meets the box at t ≈ 25 s, detours in SD23oC and rejoins the
  // triangle by t ≈ 36 s (Figs. 11–12). The log leaves the frames out
  // (--log-frames none): the truth, estimates, commands and modes are all
  // the assertions need.
  const std::string dir = MakeTempDir();
  const std::string log = dir + "/run.lcm";
  const ToolResult result = RunTool({kSim, "--inproc", kConfig, "--duration", "40", "--log", log, "--log-frames",
                                     "none", "--metrics", dir + "/metrics.json"},
                                    -1, 0, 900);
  ASSERT_EQ(0, result.exit_code) << result.stderr_text;
  EXPECT_THAT(result.stderr_text, HasSubstr("stopped (finished) at t = 40.00 s: 800 ticks"));
  EXPECT_THAT(result.stderr_text, HasSubstr(" 0 missed commands"));
  EXPECT_THAT(result.stderr_text, HasSubstr(" 0 handler errors"));
  const LoggedRun run = ReadLog(log);
  for (const char* channel : {"SIM.CLOCK", "R2.DETECTIONS", "R3.LEADER_ESTIMATE", "R2.CMD", "R3.MODE",
                              "TEAM.FORMATION", "R1.POSE_TRUTH"}) {
    EXPECT_GT(run.channels.count(channel), 0u) << channel;
  }
  EXPECT_EQ(run.channels.count("R1.IMAGE"), 0u) << "--log-frames none";
  EXPECT_EQ(3 * 800, run.commands);  // one per robot per tick, ticks 0..799
  // The summary counts every mode change but each robot's initial mode.
  size_t switches = 0;
  for (const auto& [robot, modes] : run.modes) switches += modes.size() - 1;
  EXPECT_THAT(result.stderr_text, HasSubstr(" " + std::to_string(switches) + " mode switches"));
  // R3 avoided the box (an SD23oC episode) and ends in S13S23C, R2 in SB12C.
  ASSERT_FALSE(run.modes.at(3).empty());
  EXPECT_NE(std::find(run.modes.at(3).begin(), run.modes.at(3).end(), "SD23oC"), run.modes.at(3).end())
      << ModeHistory(run);
  EXPECT_EQ("S13S23C", run.modes.at(3).back()) << ModeHistory(run);
  EXPECT_EQ("SB12C", run.modes.at(2).back()) << ModeHistory(run);
  // Worst errors: R2's slot from 5 s on within 5 % and 5°, through the
  // sinusoid's turns; the whole triangle over the last 4 s, after R3's
  // detour, within 10 % (perception noise and the 15-20 % corrupted frames
  // make it wiggle, not drift).
  const SlotError r2 = WorstR2SlotError(run, 100, 800);
  EXPECT_LT(r2.separation, 0.05);
  EXPECT_LT(r2.bearing, 5.0 * 3.14159265358979323846 / 180);
  EXPECT_LT(WorstTriangleError(run, 720), 0.10);
  EXPECT_EQ(0, ContactTicks(run)) << "ticks with a truck touching something";
  // Means and the verdict, from the report's metrics of the same run.
  cv::FileStorage metrics(dir + "/metrics.json", cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  ASSERT_TRUE(metrics.isOpened());
  EXPECT_EQ(1, static_cast<int>(metrics["success"])) << static_cast<std::string>(metrics["verdict"]);
  const cv::FileNode two = metrics["robots"][1], three = metrics["robots"][2];
  EXPECT_LT(static_cast<double>(two["separation_tracking_error_mean_pct"]), 2.0);
  EXPECT_LT(static_cast<double>(two["bearing_tracking_error_mean_deg"]), 4.0);
  EXPECT_LT(static_cast<double>(three["separation_tracking_error_mean_pct"]), 8.0);  // the detour included
  EXPECT_LT(static_cast<double>(three["final_separation_error_pct"]), 5.0);
  EXPECT_GE(static_cast<double>(three["formation_held_fraction"]), 0.9);
  EXPECT_GT(static_cast<double>(three["planned_excursion_s"]), 1.0);
  EXPECT_LE(static_cast<double>(three["longest_recovery_s"]), 0.5);
  std::filesystem::remove_all(dir);
}

TEST(FormationSim, WithoutDurationRunsTheConfigsDuration) {
  // paper_leader_following.yaml lasts 90 s; stop it early with SIGINT: the
  // run must have started (no argument error) and stop cleanly.
  const std::string config = std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_leader_following.yaml";
  const ToolResult result = RunTool({kSim, "--inproc", config, "--quiet"}, 1.5, SIGINT, 60);
  EXPECT_EQ(0, result.exit_code) << "terminated by signal " << result.term_signal << "; " << result.stderr_text;
  EXPECT_LT(result.seconds_after_signal, 2.0 * kSanitizerSlowdown);
}

TEST(FormationSim, BadArgumentsExitTwo) {
  EXPECT_EQ(2, RunTool({kSim}).exit_code);
  EXPECT_EQ(2, RunTool({kSim, "/nonexistent.yaml", "--inproc"}).exit_code);
  EXPECT_EQ(2, RunTool({kSim, kConfig, "--inproc", "--duration", "-3"}).exit_code);
  EXPECT_EQ(2, RunTool({kSim, kConfig, "--inproc", "--duration", "0"}).exit_code);
  EXPECT_EQ(2, RunTool({kSim, kConfig, "--inproc", "--warp-speed"}).exit_code);
  EXPECT_EQ(0, RunTool({kSim, "--help"}).exit_code);
  // Strict values (tools/cli/command_line.h): nothing is read as 0 or
  // ignored, and the run does not start.
  const std::vector<std::pair<std::vector<std::string>, std::string>> strict = {
      {{"--seed", "abc"}, "formation_sim: --seed 'abc': expected a number"},
      {{"--seed", "-5"}, "formation_sim: --seed -5: expected an integer >= 0"},
      {{"--seed", "1.5"}, "formation_sim: --seed 1.5: expected an integer >= 0"},
      {{"--duration", "abc"}, "formation_sim: --duration 'abc': expected a number"},
      {{"--duration", "3x"}, "formation_sim: --duration '3x': expected a number"},
      {{"extra.yaml"}, "formation_sim: unexpected argument 'extra.yaml'"},
  };
  for (const auto& [extra, message] : strict) {
    std::vector<std::string> args{kSim, kConfig, "--inproc"};
    args.insert(args.end(), extra.begin(), extra.end());
    const ToolResult result = RunTool(args);
    EXPECT_EQ(2, result.exit_code) << message;
    EXPECT_THAT(result.stderr_text, HasSubstr(message));
    EXPECT_THAT(result.stderr_text, ::testing::Not(HasSubstr("stopped"))) << "the run started";
  }
}

TEST(FormationSim, WithoutInprocTheNodesURLMustBeGiven) {
  // The default URL is memq://, formation_node's too: it sends nothing onto
  // a network, and reaches no other process — so a run whose nodes are
  // elsewhere says so at once instead of waiting for nodes that cannot come.
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{kSim, kConfig, "--duration", "1"},
        std::vector<std::string>{kSim, kConfig, "--duration", "1", "--lcm-url", "memq://"}}) {
    const ToolResult result = RunTool(args);
    EXPECT_EQ(2, result.exit_code);
    EXPECT_THAT(result.stderr_text, HasSubstr("formation_sim: without --inproc"));
    EXPECT_THAT(result.stderr_text, HasSubstr("--lcm-url"));
  }
}

}  // namespace
}  // namespace omniform::testing
