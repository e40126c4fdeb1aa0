// §VI-B.4 (Fig. 21) end to end: formation_sim --inproc on
// configs/paper_box.yaml for 15 s (the first line of g(t)), vision in the
// loop (rendered frames, 17.5 % corrupted). The team carries the box in its
// midst: the box, declared carried, is no obstacle to any robot's vision
// (no SDoC, no CollisionRecovery) and no collision in the verdict; and the
// targets of the scenario: contact with all three trucks ≥ 95 % of the time
// after settling, the box within 0.15 m of the path g(t) carries it along.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core/persistence.hpp>

#include <filesystem>
#include <string>

#include "tools/logged_run.h"
#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

const std::string kSim = std::string(OMNIFORM_BINARY_DIR) + "/formation_sim";
const std::string kConfig = std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_box.yaml";

struct BoxRun {
  std::string dir;
  LoggedRun run;
  cv::FileStorage metrics;
};

// One 15 s run, shared by the tests below (each would otherwise pay for it).
const BoxRun& TheBoxRun() {
  static BoxRun run;
  static bool ran = false;
  if (!ran) {
    ran = true;
    run.dir = MakeTempDir();
    const std::string log = run.dir + "/run.lcm";
    const ToolResult result = RunTool({kSim, "--inproc", kConfig, "--duration", "15", "--log", log, "--log-frames",
                                       "none", "--metrics", run.dir + "/metrics.json", "--quiet"},
                                      -1, 0, 600);
    EXPECT_EQ(0, result.exit_code) << result.stderr_text;
    run.run = ReadLog(log);
    run.metrics.open(run.dir + "/metrics.json", cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  }
  return run;
}

TEST(PaperBox, TheCarriedBoxIsNeitherAnObstacleNorACollision) {
  const BoxRun& box = TheBoxRun();
  ASSERT_TRUE(box.metrics.isOpened());
  // The followers stay in their formation modes (the first frames may find
  // no leader yet): the box at their bumpers starts no SDoC and no recovery.
  ASSERT_EQ(1u, box.run.modes.count(2));
  ASSERT_EQ(1u, box.run.modes.count(3));
  for (const std::string& mode : box.run.modes.at(2)) EXPECT_THAT(mode, ::testing::AnyOf("AutonNavig", "SB12C"));
  for (const std::string& mode : box.run.modes.at(3)) EXPECT_THAT(mode, ::testing::AnyOf("AutonNavig", "B13B23C"));
  // Every truck touches the box, and that is no collision; nothing else is touched.
  const cv::FileNode collisions = box.metrics["collisions"];
  EXPECT_EQ(0, static_cast<int>(collisions["robot_robot"]));
  EXPECT_EQ(0, static_cast<int>(collisions["robot_obstacle"]));
  EXPECT_EQ(0, static_cast<int>(collisions["robot_object"]));
  EXPECT_GT(ContactTicks(box.run), 0);
  EXPECT_GE(static_cast<double>(box.metrics["object"]["contact_fraction"]), 0.95);
  EXPECT_THAT(static_cast<std::string>(box.metrics["verdict"]), ::testing::Not(::testing::HasSubstr("collisions")));
}

TEST(PaperBox, TheBoxStaysInContactWithAllThreeAndOnThePath) {
  const BoxRun& box = TheBoxRun();
  ASSERT_TRUE(box.metrics.isOpened());
  // The targets of docs/RESULTS.md over the run's first 15 s (g(t)'s first
  // line). The grasp's squeeze (objects[0].squeeze_n, controllers/
  // grasp_pressure.h) keeps the box pressed against R1 as well; the shape
  // alone left R1 about 0 N and this run at 0.80. Measured 1.00 here (40 s
  // sweeps with the arc, seeds 42000-42019 and 44000-44019: median 0.98,
  // worst 0.97).
  EXPECT_GE(static_cast<double>(box.metrics["object"]["contact_all_fraction"]), 0.95);
  // Measured 0.005 m here (sweeps: 0.07 m worst over 40 s, the arc included).
  // The path is g(t)'s line, on which a box pushed ahead of or behind its
  // place along the path is still on it.
  EXPECT_LE(static_cast<double>(box.metrics["object"]["path_error_max_m"]), 0.15);
}

}  // namespace
}  // namespace omniform::testing
