// Geometric sensing end to end (DESIGN.md "Geometric sensing"): the paper's
// scenario with the simulator sensing from its truth instead of rendering
// keeps the triangle past the box as the rendered run does, with no frame
// drawn; and formation_sensing_fit measures a rendered run and writes a
// model that loads and agrees with the defaults it was fitted to.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <opencv2/core/persistence.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "omniform/config/scenario_config.h"
#include "tools/logged_run.h"
#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

using ::testing::HasSubstr;

const std::string kSim = std::string(OMNIFORM_BINARY_DIR) + "/formation_sim";
const std::string kFit = std::string(OMNIFORM_BINARY_DIR) + "/formation_sensing_fit";
const std::string kSource = OMNIFORM_SOURCE_DIR;

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// paper_switching.yaml with `mode: geometric` in its sensing block.
std::string GeometricSwitchingConfig(const std::string& dir) {
  std::string text = ReadText(kSource + "/configs/paper_switching.yaml");
  const size_t at = text.find("\nsensing:\n");
  EXPECT_NE(std::string::npos, at);
  text.insert(at + 10, "  mode: geometric\n");
  const std::string path = dir + "/paper_switching_geometric.yaml";
  std::ofstream(path) << text;
  return path;
}

TEST(GeometricSensing, PaperScenarioHoldsTheTriangleWithoutRenderingAFrame) {
  const std::string dir = MakeTempDir();
  const std::string config = GeometricSwitchingConfig(dir);
  const std::string log = dir + "/run.lcm";
  const ToolResult result = RunTool(
      {kSim, "--inproc", config, "--duration", "40", "--log", log, "--metrics", dir + "/metrics.json"}, -1, 0, 600);
  ASSERT_EQ(0, result.exit_code) << result.stderr_text;
  EXPECT_THAT(result.stderr_text, HasSubstr("stopped (finished) at t = 40.00 s: 800 ticks"));
  EXPECT_THAT(result.stderr_text, HasSubstr(" 0 missed commands"));
  const LoggedRun run = ReadLog(log);
  EXPECT_EQ(0u, run.channels.count("R1.IMAGE")) << "no frame is drawn (the log keeps frames by default)";
  EXPECT_GT(run.channels.count("R2.DETECTIONS"), 0u);
  EXPECT_GT(run.channels.count("R3.OBSTACLE"), 0u);
  // What the rendered run does (formation_sim_test): R3 detours round the
  // box in SD23oC and rejoins; R2 keeps its slot; no contact.
  EXPECT_NE(std::find(run.modes.at(3).begin(), run.modes.at(3).end(), "SD23oC"), run.modes.at(3).end())
      << ModeHistory(run);
  EXPECT_EQ("S13S23C", run.modes.at(3).back()) << ModeHistory(run);
  EXPECT_EQ("SB12C", run.modes.at(2).back()) << ModeHistory(run);
  const SlotError r2 = WorstR2SlotError(run, 100, 800);
  EXPECT_LT(r2.separation, 0.05);
  EXPECT_LT(WorstTriangleError(run, 720), 0.10);
  EXPECT_EQ(0, ContactTicks(run));
  cv::FileStorage metrics(dir + "/metrics.json", cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  ASSERT_TRUE(metrics.isOpened());
  EXPECT_EQ(1, static_cast<int>(metrics["success"])) << static_cast<std::string>(metrics["verdict"]);
  EXPECT_EQ(0, static_cast<int>(metrics["frames"]["rendered"]));
  const cv::FileNode two = metrics["robots"][1], three = metrics["robots"][2];
  EXPECT_LT(static_cast<double>(two["separation_tracking_error_mean_pct"]), 2.0);
  EXPECT_LT(static_cast<double>(three["separation_tracking_error_mean_pct"]), 8.0);
  EXPECT_LT(static_cast<double>(three["final_separation_error_pct"]), 5.0);
  std::filesystem::remove_all(dir);
}

TEST(GeometricSensing, TheFitOfARenderedRunLoadsAndAgreesWithTheDefaults) {
  const std::string dir = MakeTempDir();
  const std::string log = dir + "/fit.lcm";
  const std::string config = kSource + "/configs/sensing_fit.yaml";
  // 8 s, seed 2 (the defaults were fitted on 40 s of seed 1); frames out of the log.
  ASSERT_EQ(0, RunTool({kSim, "--inproc", config, "--duration", "8", "--seed", "2", "--log", log, "--log-frames",
                        "none", "--quiet"},
                       -1, 0, 600)
                   .exit_code);
  const std::string out = dir + "/fitted.yaml";
  const ToolResult fit = RunTool({kFit, log, "--config", config, "--out", out, "--json", dir + "/fit.json"}, -1, 0, 120);
  ASSERT_EQ(0, fit.exit_code) << fit.stderr_text;
  const config::ScenarioConfig fitted = config::LoadScenarioConfig(out);
  const config::GeometricSensingParams defaults;
  const auto bearing = [](const config::GeometricSensingParams& p, double rho) {
    return p.bearing_sigma[0] + p.bearing_sigma[1] * rho;
  };
  const auto range = [](const config::GeometricSensingParams& p, double rho) {
    return p.range_sigma[0] + p.range_sigma[1] * rho * rho;
  };
  // Another seed and a fifth of the data: the σs at 1 and 2 m within a
  // factor of 2 of the defaults' (a robust σ of a few hundred samples per bin
  // is within ~10 %; the bins present differ with the seed's geometry).
  for (const double rho : {1.0, 2.0}) {
    EXPECT_GT(bearing(fitted.sensing.geometric, rho), 0.5 * bearing(defaults, rho)) << rho;
    EXPECT_LT(bearing(fitted.sensing.geometric, rho), 2.0 * bearing(defaults, rho)) << rho;
    EXPECT_GT(range(fitted.sensing.geometric, rho), 0.5 * range(defaults, rho)) << rho;
    EXPECT_LT(range(fitted.sensing.geometric, rho), 2.0 * range(defaults, rho)) << rho;
  }
  EXPECT_GT(fitted.sensing.geometric.detection_probability, 0.9);
  // Everything but sensing.geometric kept: the comment lines and the robots.
  const std::string written = ReadText(out);
  EXPECT_THAT(written, HasSubstr("# The run tools/formation_sensing_fit measures"));
  EXPECT_EQ(5u, fitted.robots.size());
  // A log without detections: exit 1; no log: exit 2.
  EXPECT_EQ(2, RunTool({kFit, dir + "/absent.lcm"}).exit_code);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace omniform::testing
