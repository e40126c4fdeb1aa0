// formation_bridge --robot I CONFIG: drives one real truck (DESIGN.md
// "Processes and data flow"). Frames from the robot's camera
// go out on R<I>.IMAGE as formation_sim's do; commands on R<I>.CMD go to the
// truck's radio over a serial port (bridge/truck_protocol.h), stopped by a
// watchdog when they cease. Run formation_node --robot I --clock wall CONFIG
// beside it (hardware runs on the wall clock).
//
//   formation_bridge --robot I CONFIG [--video SRC] [--serial DEV] [--baud N]
//                    [--loop] [--lcm-url URL] [--duration S] [--quiet]
//
// Exit codes: 0 done (SIGINT/SIGTERM, --duration, or the end of a video
// file), 1 an agent failed, 2 bad arguments or config. On every exit the
// truck is sent a stop frame first.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "cli/command_line.h"
#include "cli/robot_scenario.h"
#include "omniform/agents/bus.h"
#include "omniform/agents/clock.h"
#include "omniform/agents/process.h"
#include "omniform/bridge/camera_publisher.h"
#include "omniform/bridge/drive_calibration.h"
#include "omniform/bridge/truck_link.h"
#include "omniform/config/scenario_config.h"

namespace {

const char* kKeys =
    "{@config   |        | scenario YAML with an optional bridge section (see configs/README.md)}"
    "{robot     |        | robot number I, 1..n: the truck this bridge drives}"
    "{video     |        | camera: a V4L2 device (/dev/video0), an index (0) or a video file (default: bridge.video.source)}"
    "{serial    |        | serial device of the truck's radio (default: bridge.serial.device)}"
    "{baud      | 0      | serial baud rate (default: bridge.serial.baud)}"
    "{loop      | false  | start a video file again at its end (default: bridge.video.loop; else exit 0 there)}"
    "{lcm-url   | udpm://239.255.76.67:7667?ttl=0 | LCM URL; frames travel JPEG-encoded over udpm://}"
    "{duration  | -1     | stop after S seconds of wall time (default: until SIGINT/SIGTERM)}"
    "{quiet     | false  | no status lines}";

void PrintStatus(int robot, const omniform::bridge::CameraPublisherStats& camera,
                 const omniform::bridge::TruckLinkStats& link, const std::string& device) {
  std::fprintf(stderr,
               "formation_bridge: R%d frames %llu published (%llu refused, %llu resized); commands %llu; serial %s %s, "
               "%llu frames sent, %llu watchdog stops, %llu disconnects; truck: %llu status frames, %llu malformed, "
               "%llu bytes skipped",
               robot, static_cast<unsigned long long>(camera.published),
               static_cast<unsigned long long>(camera.refused), static_cast<unsigned long long>(camera.resized),
               static_cast<unsigned long long>(link.commands), device.c_str(),
               link.connected ? "connected" : "DISCONNECTED", static_cast<unsigned long long>(link.frames_sent),
               static_cast<unsigned long long>(link.watchdog_stops), static_cast<unsigned long long>(link.disconnects),
               static_cast<unsigned long long>(link.status_frames),
               static_cast<unsigned long long>(link.decoder.malformed()),
               static_cast<unsigned long long>(link.decoder.skipped_bytes));
  if (link.status_frames > 0 && link.last_status.battery_decivolts > 0) {
    std::fprintf(stderr, ", battery %.1f V", 0.1 * link.last_status.battery_decivolts);
  }
  std::fprintf(stderr, "\n");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace omniform;
  agents::BlockTerminationSignals();
  cli::CommandLine command_line(argc, argv, kKeys,
                                "formation_bridge: drives a real truck (camera -> R<I>.IMAGE, R<I>.CMD -> serial "
                                "radio). Usage: formation_bridge --robot I CONFIG [options]");
  if (!command_line.Ok()) return command_line.ExitCode();
  const std::string config_path = command_line.Positional(0);
  if (config_path.empty()) {
    std::fprintf(stderr, "formation_bridge: a CONFIG file is required (see --help)\n");
    return cli::kExitBadInput;
  }
  if (!command_line.Has("robot")) {
    std::fprintf(stderr, "formation_bridge: --robot I is required (see --help)\n");
    return cli::kExitBadInput;
  }
  const int robot = command_line.Get<int>("robot");
  const bool quiet = command_line.Get<bool>("quiet");
  const double duration = command_line.Get<double>("duration");
  if (duration != -1.0 && !(duration > 0)) {
    std::fprintf(stderr, "formation_bridge: --duration %g: expected seconds > 0\n", duration);
    return cli::kExitBadInput;
  }

  const std::optional<config::ScenarioConfig> loaded = cli::LoadRobotScenario("formation_bridge", config_path, robot);
  if (!loaded) return cli::kExitBadInput;
  const config::ScenarioConfig& scenario = *loaded;
  config::BridgeConfig bridge = scenario.bridge;
  if (command_line.Has("video")) bridge.video.source = command_line.Get<std::string>("video");
  if (command_line.Has("serial")) bridge.serial.device = command_line.Get<std::string>("serial");
  if (command_line.Get<bool>("loop")) bridge.video.loop = true;
  const int baud = command_line.Get<int>("baud");
  if (baud != 0) {
    const std::vector<int>& rates = config::SupportedBaudRates();
    if (std::find(rates.begin(), rates.end(), baud) == rates.end()) {
      std::fprintf(stderr, "formation_bridge: --baud %d: expected a standard baud rate (9600, 57600, 115200, ...)\n",
                   baud);
      return cli::kExitBadInput;
    }
    bridge.serial.baud = baud;
  }
  if (bridge.video.source.empty() || bridge.serial.device.empty()) {
    std::fprintf(stderr, "formation_bridge: --video and --serial may not be empty\n");
    return cli::kExitBadInput;
  }

  std::unique_ptr<agents::Bus> bus;
  try {
    bus = std::make_unique<agents::Bus>(command_line.Get<std::string>("lcm-url"));
  } catch (const agents::BusError& e) {
    std::fprintf(stderr, "formation_bridge: --lcm-url: %s\n", e.what());
    return cli::kExitBadInput;
  }
  const bool jpeg = bus->url().rfind("udpm://", 0) == 0;
  agents::WallClock wall_clock;
  const config::RobotConfig& robot_config = scenario.Robot(robot);

  std::unique_ptr<bridge::TruckLink> link;
  std::unique_ptr<bridge::CameraPublisher> camera;
  try {
    const bridge::DriveCalibration calibration(bridge.drive, robot_config.truck);
    bridge::TruckLinkParams link_params;
    link_params.robot = robot;
    link_params.serial = bridge.serial;
    link_params.watchdog_timeout = bridge.watchdog_timeout;
    link = std::make_unique<bridge::TruckLink>(*bus, wall_clock, link_params, calibration);
    bridge::CameraPublisherParams camera_params;
    camera_params.robot = robot;
    camera_params.video = bridge.video;
    camera_params.width = robot_config.camera.width;
    camera_params.height = robot_config.camera.height;
    camera_params.jpeg = jpeg;
    camera = std::make_unique<bridge::CameraPublisher>(*bus, wall_clock, camera_params,
                                                       [] { agents::RequestExit(0, "end of the video file"); });
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "formation_bridge: %s\n", e.what());
    return cli::kExitBadInput;
  }

  bus->Start();
  link->Start();
  camera->Start();
  if (!quiet) {
    std::fprintf(stderr,
                 "formation_bridge: robot %d of '%s': video %s (%s%s), serial %s at %d baud, watchdog %.0f ms, %s "
                 "(frames %s)\n",
                 robot, scenario.name.c_str(), bridge.video.source.c_str(), camera->is_file() ? "file" : "device",
                 bridge.video.loop && camera->is_file() ? ", looping" : "", bridge.serial.device.c_str(),
                 bridge.serial.baud, bridge.watchdog_timeout * 1e3, bus->url().c_str(), jpeg ? "JPEG" : "raw YUYV");
  }
  agents::ExitRequest request;
  const auto started = wall_clock.NowMicros();
  for (;;) {
    double wait = 2.0;
    if (duration > 0) {
      const double left = duration - static_cast<double>(wall_clock.NowMicros() - started) * 1e-6;
      if (left <= 0) {
        request = {0, "duration"};
        break;
      }
      wait = std::min(wait, left);
    }
    if (const auto done = agents::WaitForExitFor(wait)) {
      request = *done;
      break;
    }
    if (!quiet && wait >= 2.0) PrintStatus(robot, camera->stats(), link->stats(), bridge.serial.device);
  }
  // The camera first; then the link, whose Stop() sends the truck a stop frame.
  camera->Stop();
  link->Stop();
  bus->Stop();
  if (!quiet) {
    std::fprintf(stderr, "formation_bridge: stopped (%s); ", request.reason.c_str());
    PrintStatus(robot, camera->stats(), link->stats(), bridge.serial.device);
  }
  const uint64_t handler_errors = camera->handler_errors() + link->handler_errors();
  if (request.exit_code == 0 && handler_errors > 0 && !quiet) {
    std::fprintf(stderr, "formation_bridge: %llu handler errors\n", static_cast<unsigned long long>(handler_errors));
  }
  return request.exit_code;
}
