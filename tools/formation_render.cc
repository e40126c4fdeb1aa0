// formation_render CONFIG: what each robot's omnidirectional camera sees at
// the start of a scenario, as PNG files — the clean image and one of each
// analog-link corruption the simulator makes (docs/DESIGN.md "Simulator"; the
// paper's §VI). Useful to check a camera calibration or
// colour thresholds against the renderer.
//
//   formation_render CONFIG [--robot I] [--out DIR]
//
// Exit codes: 0 done, 2 bad arguments or config.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

#include "cli/command_line.h"
#include "omniform/config/scenario_config.h"
#include "omniform/sim/omni_renderer.h"
#include "omniform/sim/sim_world.h"

namespace {

const char* kKeys =
    "{@config | | scenario YAML}"
    "{robot   | 0 | robot whose camera to draw (default: every robot)}"
    "{out     | . | directory for the PNG files}";

bool WritePng(const omniform_msgs::frame_t& frame, const std::string& path) {
  if (frame.size == 0) return false;
  const cv::Mat yuyv(frame.height, frame.width, CV_8UC2, const_cast<uint8_t*>(frame.data.data()));
  cv::Mat bgr;
  cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
  return cv::imwrite(path, bgr);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace omniform;
  cli::CommandLine command_line(argc, argv, kKeys, "formation_render: the rendered omni images of a scenario's start");
  if (!command_line.Ok()) return command_line.ExitCode();
  const std::string config_path = command_line.Positional(0);
  const std::string out = command_line.Get<std::string>("out");
  if (config_path.empty()) {
    std::fprintf(stderr, "formation_render: a CONFIG file is required (see --help)\n");
    return cli::kExitBadInput;
  }
  config::ScenarioConfig scenario;
  try {
    scenario = config::LoadScenarioConfig(config_path);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return cli::kExitBadInput;
  }
  const int only = command_line.Get<int>("robot");
  if (only < 0 || only > static_cast<int>(scenario.robots.size())) {
    std::fprintf(stderr, "formation_render: --robot %d: %s has robots 1..%zu\n", only, config_path.c_str(),
                 scenario.robots.size());
    return cli::kExitBadInput;
  }
  std::error_code error;
  std::filesystem::create_directories(out, error);
  sim::SimWorld world(scenario);
  sim::OmniRenderer clean(scenario, {false, true, false});
  sim::OmniRenderer noisy(scenario);
  for (int robot = 1; robot <= static_cast<int>(scenario.robots.size()); ++robot) {
    if (only != 0 && robot != only) continue;
    omniform_msgs::frame_t frame{};
    clean.Render(robot, world, 0, &frame);
    const std::string base = out + "/robot_" + std::to_string(robot) + "_";
    if (!WritePng(frame, base + "clean.png")) {
      std::fprintf(stderr, "formation_render: cannot write %sclean.png\n", base.c_str());
      return cli::kExitBadInput;
    }
    // The first tick at which each corruption happens, drawn with noise on.
    for (sim::Corruption kind : {sim::Corruption::kNone, sim::Corruption::kTearing, sim::Corruption::kSnow,
                                 sim::Corruption::kColorBleeding, sim::Corruption::kLostSync}) {
      int64_t tick = 0;
      while (tick < 100000 && noisy.CorruptionOf(robot, tick) != kind) ++tick;
      if (tick == 100000) continue;  // corruption_fraction 0 (or 1)
      noisy.Render(robot, world, tick, &frame);
      WritePng(frame, base + (kind == sim::Corruption::kNone ? std::string("noisy") : sim::ToString(kind)) + ".png");
    }
    std::printf("%s{clean,noisy,tearing,snow,color_bleeding,lost_sync}.png\n", base.c_str());
  }
  return cli::kExitOk;
}
