// The scale scenarios (configs/scale_*.yaml, tools/gen-scale-configs) end to
// end, briefly: formation_sim CONFIG --inproc (run.threads: pool) for a few
// simulated seconds each, so that the three fit a CI budget on two cores.
// Each run must finish with every lockstep tick answered and no handler
// error, touch nothing (no robot-robot or robot-obstacle contact), and hold
// its formation: the robots start at their places, so by the end every
// follower is still within 5 % of its separations (the report's final
// separation error, over the last 5 s), but for the convoy (below).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core/persistence.hpp>

#include <string>

#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

const std::string kSim = std::string(OMNIFORM_BINARY_DIR) + "/formation_sim";

std::string Config(const std::string& name) { return std::string(OMNIFORM_SOURCE_DIR) + "/configs/" + name; }

struct ScaleRun {
  ToolResult result;
  cv::FileStorage metrics;
};

ScaleRun RunScale(const std::string& config, const std::string& duration_s) {
  ScaleRun run;
  const std::string dir = MakeTempDir();
  const std::string metrics = dir + "/metrics.json";
  run.result = RunTool({kSim, Config(config), "--inproc", "--duration", duration_s, "--metrics", metrics}, -1, 0, 300);
  run.metrics.open(metrics, cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  return run;
}

// Ran to the end, every tick answered; no contact; every follower within
// `max_final_error_pct` of its separations at the end.
void ExpectHeld(const ScaleRun& run, int robots, double max_final_error_pct) {
  ASSERT_EQ(0, run.result.exit_code) << run.result.stderr_text;
  EXPECT_THAT(run.result.stderr_text, ::testing::HasSubstr("stopped (finished)"));
  EXPECT_THAT(run.result.stderr_text, ::testing::HasSubstr(" 0 missed commands"));
  EXPECT_THAT(run.result.stderr_text, ::testing::HasSubstr(" 0 handler errors"));
  ASSERT_TRUE(run.metrics.isOpened());
  const cv::FileNode collisions = run.metrics["collisions"];
  EXPECT_EQ(0, static_cast<int>(collisions["robot_robot"]));
  EXPECT_EQ(0, static_cast<int>(collisions["robot_obstacle"]));
  const cv::FileNode list = run.metrics["robots"];
  ASSERT_EQ(static_cast<size_t>(robots), list.size());
  for (const cv::FileNode& robot : list) {
    const int id = static_cast<int>(robot["id"]);
    if (id == 1) continue;
    ASSERT_FALSE(robot["final_separation_error_pct"].empty()) << "R" << id;
    EXPECT_LE(static_cast<double>(robot["final_separation_error_pct"]), max_final_error_pct) << "R" << id;
  }
}

// Two test programs of this file (tests/tools/CMakeLists.txt): the wedge and
// the convoy in scale_scenarios_test, the 1 000 robots in scale_1000_test.
#if !OMNIFORM_SCALE_1000

double TimeInMode(const ScaleRun& run, int robot, const std::string& mode) {
  for (const cv::FileNode& r : run.metrics["robots"]) {
    if (static_cast<int>(r["id"]) != robot) continue;
    const cv::FileNode t = r["time_in_mode_s"][mode];
    return t.empty() ? 0.0 : static_cast<double>(t);
  }
  return 0.0;
}

// 30 robots, rendered frames and two-band collars: the vision in the loop.
TEST(ScaleScenarios, Wedge30HoldsItsWedge) {
  const ScaleRun run = RunScale("scale_wedge30.yaml", "8");
  ExpectHeld(run, 30, 5.0);
  // Every follower but R2 keeps two leaders (S S C): R30's, with both leaders
  // in view, is in force most of the run.
  EXPECT_GT(TimeInMode(run, 30, "S2230S2430C"), 2.0);
}

// 100 robots, geometric sensing, the staggered lattice's first 30 s (the
// passage is 12 m ahead, past this run), as formation_bench runs it. A chain
// of 99 followers, each feeding its leaders' velocities forward (eqs. 20-21),
// amplifies their estimates' errors down it, and R1's start-up speed steps
// reach the tail at about 30 s; with the scale configs' feed-forward (the
// leaders' commands measure them, k1 = k2 = 0.3, v_i only, and led by the
// follower's truck lag: tools/gen-scale-configs) every follower holds its
// place (measured, 30 s, seeds 63000-63009: the worst final separation error
// of the 99 at most 0.52 %; seed 1: 0.15 %. Without the truck lag undone,
// seed 1: 14 of them beyond 5 %, the worst 8.5 %; 10 s, with the EKF's v_i,
// k1 = k2 = 1 and ω_i fed forward, seed 1: 66 beyond 5 %, the worst 15.6 %).
TEST(ScaleScenarios, Convoy100HoldsTheLattice) {
  const ScaleRun run = RunScale("scale_convoy100.yaml", "30");
  ExpectHeld(run, 100, 5.0);
  // R3 keeps its two leaders (S S C on R1 and R2) in the lattice.
  EXPECT_GT(TimeInMode(run, 3, "S13S23C"), 20.0);
}

#else

// 1 000 robots, geometric sensing, a few seconds of the lattice.
TEST(ScaleScenarios, Lattice1000HoldsItsLattice) {
  const ScaleRun run = RunScale("scale_1000.yaml", "3");
  ExpectHeld(run, 1000, 5.0);
}

#endif

}  // namespace
}  // namespace omniform::testing
