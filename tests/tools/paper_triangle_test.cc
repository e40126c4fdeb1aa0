// §VI-B.2 (Figs. 14–15) end to end: formation_sim --inproc on
// configs/paper_triangle_line.yaml, the triangle driven by the centralized
// observer (estimators.controller_input: team_localizer) with pure feedback.
// The followers stay in their formation modes on the localizer's estimates,
// whose separation error is small (paper: 3.2 % and 5.5 %), and trail
// farther than desired while the leader moves ("the actual separation
// distance is always greater than that desired during motion").
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <opencv2/core/persistence.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tools/logged_run.h"
#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

using ::testing::HasSubstr;

const std::string kSim = std::string(OMNIFORM_BINARY_DIR) + "/formation_sim";
const std::string kConfig = std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_triangle_line.yaml";

TEST(PaperTriangle, LineWithTheCentralizedObserverHoldsTheTriangleFartherThanDesired) {
  const std::string dir = MakeTempDir();
  const std::string log = dir + "/run.lcm";
  const ToolResult result = RunTool({kSim, "--inproc", kConfig, "--duration", "15", "--log", log, "--log-frames",
                                     "none", "--metrics", dir + "/metrics.json"},
                                    -1, 0, 600);
  ASSERT_EQ(0, result.exit_code) << result.stderr_text;
  EXPECT_THAT(result.stderr_text, HasSubstr(" 0 missed commands"));
  EXPECT_THAT(result.stderr_text, HasSubstr(" 0 handler errors"));
  const LoggedRun run = ReadLog(log);
  EXPECT_EQ(3 * 300, run.commands);  // every robot answered every tick: nobody waited in vain
  // One estimate per follower and leader a tick, from robot 1's node (R3's
  // two leaders), and no second source: the followers ran no EKF.
  EXPECT_GT(run.channels.count("TEAM.POSE"), 0u);
  EXPECT_EQ(300, run.channels.count("R2.LEADER_ESTIMATE") ? run.channels.at("R2.LEADER_ESTIMATE") : 0);
  EXPECT_EQ(600, run.channels.count("R3.LEADER_ESTIMATE") ? run.channels.at("R3.LEADER_ESTIMATE") : 0);
  // In formation from the first second on (the acquisition: R3 may take
  // SB13C until R2's pose has been solved for the switching's dwell), never
  // lost after it.
  ASSERT_EQ(1u, run.mode_events.count(2));
  ASSERT_EQ(1u, run.mode_events.count(3));
  for (const auto& [robot, events] : run.mode_events) {
    for (const LoggedMode& event : events) {
      if (event.mode.tick > 20) ADD_FAILURE() << "R" << robot << " switched at tick " << event.mode.tick << "\n" << ModeHistory(run);
    }
  }
  EXPECT_EQ("SB12C", run.modes.at(2).back()) << ModeHistory(run);
  EXPECT_EQ("S13S23C", run.modes.at(3).back()) << ModeHistory(run);
  EXPECT_EQ(0, ContactTicks(run));

  cv::FileStorage metrics(dir + "/metrics.json", cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  ASSERT_TRUE(metrics.isOpened());
  const cv::FileNode two = metrics["robots"][1], three = metrics["robots"][2];
  ASSERT_EQ(2, static_cast<int>(two["id"]));
  // The centralized observer's separation error: the targets below the paper's 3.2 % and 5.5 %.
  EXPECT_LT(static_cast<double>(two["separation_estimate_error_mean_pct"]), 2.0);
  EXPECT_LT(static_cast<double>(three["separation_estimate_error_mean_pct"]), 3.0);
  EXPECT_LE(static_cast<double>(two["longest_recovery_s"]), 0.5);
  EXPECT_LE(static_cast<double>(three["longest_recovery_s"]), 0.5);
  // Pure feedback: R2's equilibrium offset of SB12C, k1 e_l = v1 cos ψ with
  // ψ ≈ 155° (the bearing lags too), is +27 % of l^d = 1 m at v1 = 0.3 m/s,
  // k1 = k2 = 1/s (tests/formation/feed_forward_test.cc derives it); the
  // vision's noise and the truck's lag move it by a few per cent. R3's mean
  // is over l13, which trails alike, and l23, whose F (eq. 20) has no v1.
  const double moving2 = static_cast<double>(two["separation_error_moving_signed_mean_pct"]);
  const double moving3 = static_cast<double>(three["separation_error_moving_signed_mean_pct"]);
  EXPECT_GT(moving2, 18.0);
  EXPECT_LT(moving2, 36.0);
  EXPECT_GT(moving3, 5.0);
  // No velocity estimated: no leader_velocity metrics.
  EXPECT_TRUE(metrics["leader_velocity"].empty() || metrics["leader_velocity"].size() == 0);
  std::filesystem::remove_all(dir);
}

TEST(PaperTriangle, AWrongControllerInputStopsTheToolWithOneLine) {
  const std::string dir = MakeTempDir();
  std::ifstream in(kConfig);
  std::stringstream text;
  text << in.rdbuf();
  std::string config = text.str();
  const std::string key = "\n  controller_input: team_localizer";
  ASSERT_NE(std::string::npos, config.find(key));
  config.replace(config.find(key), key.size(), "\n  controller_input: centralised");
  const std::string path = dir + "/bad.yaml";
  std::ofstream(path) << config;
  const ToolResult result = RunTool({kSim, "--inproc", path, "--duration", "1"});
  EXPECT_EQ(2, result.exit_code);
  EXPECT_THAT(result.stderr_text, HasSubstr(path + ": estimators.controller_input: expected one of "
                                                   "leader_observer|team_localizer, got \"centralised\""));
  EXPECT_EQ(1, std::count(result.stderr_text.begin(), result.stderr_text.end(), '\n')) << result.stderr_text;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace omniform::testing
