// formation_view: a running deployment seen live (docs/DESIGN.md "Command-line
// tools"): the report's top view with each robot's camera inset and mode
// (report/live_view.h), in an OpenCV window, while the run goes.
//
//   formation_view --lcm-url URL [--config YAML] [--view-snapshot FILE.png] [--scale S] [--quiet]
//
// It listens to R<i>.POSE_TRUTH (else TEAM.POSE), R<i>.MODE, R<i>.IMAGE,
// SIM.CLOCK and SIM.RUN_INFO (the scene comes from its config text, or from
// --config, which wins and is needed when the view starts after the run did:
// SIM.RUN_INFO goes out once, before tick 0). It keeps only each robot's
// newest state and draws at most 30 images a second on its own thread: the
// bus and a lockstep run never wait for it; the window's title and the last
// line say how many updates were drawn and how many dropped.
//
// The URL must reach the deployment: memq:// (the default of every tool)
// reaches no other process, so it is refused; the live view of an in-process
// run is `formation_sim --inproc --view`, and formation_view is for a
// distributed run, on its udpm:// URL (within the deployment's network).
//
// Ends on the window's close button, 'q' or ESC, SIGINT/SIGTERM, or when the
// run ends (SIM.CLOCK's running = false, or no SIM.CLOCK for 3 s after one
// came). Exit codes: 0 done; 1 the snapshot could not be written; 2 bad
// arguments or config, memq://, or no display without --view-snapshot.
#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli/command_line.h"
#include "cli/live_view_window.h"
#include "omniform/agents/bus.h"
#include "omniform/agents/clock.h"
#include "omniform/agents/process.h"
#include "omniform/config/config_error.h"
#include "omniform/config/scenario_config.h"
#include "omniform/report/live_view.h"

namespace {

const char* kKeys =
    "{lcm-url       |       | the deployment's LCM URL, e.g. udpm://239.255.76.67:7667?ttl=0 (memq:// reaches no other process: use formation_sim --inproc --view)}"
    "{config        |       | the run's scenario YAML (default: the config text of SIM.RUN_INFO, if the view sees it)}"
    "{view-snapshot |       | write the last image drawn to this PNG on exit}"
    "{scale         | 1     | size of the view, (0, 4]: 1 is 1040x720 px}"
    "{quiet         | false | no summary on stderr}";

constexpr const char* kProgram = "formation_view";

}  // namespace

int main(int argc, char** argv) {
  using namespace omniform;
  agents::BlockTerminationSignals();
  cli::CommandLine command_line(argc, argv, kKeys,
                                "formation_view: a running omniform deployment seen live. Usage: formation_view "
                                "--lcm-url URL [options]");
  if (!command_line.Ok()) return command_line.ExitCode();
  const bool quiet = command_line.Get<bool>("quiet");
  std::string url = command_line.Has("lcm-url") ? command_line.Get<std::string>("lcm-url") : "";
  if (url.empty()) url = "memq://";
  if (url.rfind("memq://", 0) == 0) {
    std::fprintf(stderr,
                 "%s: %s reaches no other process, so nothing would come: give the deployment's --lcm-url (e.g. "
                 "'udpm://239.255.76.67:7667?ttl=0'), or see an in-process run with formation_sim --inproc --view\n",
                 kProgram, url.c_str());
    return cli::kExitBadInput;
  }
  const double scale = command_line.Get<double>("scale");
  if (!(scale > 0.0 && scale <= 4.0)) {
    std::fprintf(stderr, "%s: --scale %g: expected a number in (0, 4]\n", kProgram, scale);
    return cli::kExitBadInput;
  }
  cli::LiveViewWindowParams params;
  params.scale = scale;
  params.snapshot_path = command_line.Has("view-snapshot") ? command_line.Get<std::string>("view-snapshot") : "";
  if (!params.snapshot_path.empty() && !std::ofstream(params.snapshot_path)) {
    std::fprintf(stderr, "%s: --view-snapshot %s: cannot be written\n", kProgram, params.snapshot_path.c_str());
    return cli::kExitBadInput;
  }
  params.show = cli::DisplayAvailable();
  if (!params.show && params.snapshot_path.empty()) {
    std::fprintf(stderr, "%s: no display (DISPLAY is not set): nothing to show; give --view-snapshot FILE.png to draw without one\n",
                 kProgram);
    return cli::kExitBadInput;
  }
  std::shared_ptr<const report::LiveViewScene> scene;
  std::vector<int> robots;
  if (command_line.Has("config") && !command_line.Get<std::string>("config").empty()) {
    try {
      const config::ScenarioConfig scenario = config::LoadScenarioConfig(command_line.Get<std::string>("config"));
      scene = std::make_shared<const report::LiveViewScene>(report::LiveViewSceneFromConfig(scenario));
      robots = scene->robots;
    } catch (const config::ConfigError& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return cli::kExitBadInput;
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "%s: --config: %s\n", kProgram, e.what());
      return cli::kExitBadInput;
    }
  }
  std::unique_ptr<agents::Bus> bus;
  try {
    bus = std::make_unique<agents::Bus>(url);
  } catch (const agents::BusError& e) {
    std::fprintf(stderr, "%s: --lcm-url: %s\n", kProgram, e.what());
    return cli::kExitBadInput;
  }
  agents::WallClock wall_clock;
  std::unique_ptr<cli::LiveViewWindow> view;
  try {
    view = std::make_unique<cli::LiveViewWindow>(*bus, wall_clock, scene, robots, params);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "%s: %s\n", kProgram, e.what());
    return cli::kExitBadInput;
  }
  view->StartAgent();
  bus->Start();
  if (!quiet) std::fprintf(stderr, "%s: listening on %s ('q' or ESC in the window to quit)\n", kProgram, url.c_str());
  // The window lives on this (the main) thread, as every highgui backend allows.
  const cli::LiveViewEnd end = view->Run([] { return agents::ExitRequested(); });
  const bool written = view->Stop();
  bus->Stop();
  if (!quiet) {
    const char* why = end == cli::LiveViewEnd::kClosed ? "window closed"
                      : end == cli::LiveViewEnd::kRunEnded ? "the run ended"
                                                           : "stopped";
    std::fprintf(stderr, "%s: %s; %s\n", kProgram, why, view->Summary().c_str());
  }
  if (!written) {
    std::fprintf(stderr, "%s: --view-snapshot %s: cannot be written\n", kProgram, params.snapshot_path.c_str());
    return cli::kExitRunFailed;
  }
  return 0;
}
