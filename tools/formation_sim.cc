// formation_sim CONFIG: the simulator process (DESIGN.md "Contract of the
// tools"). With --inproc it also runs every robot's node in this process
// over memq:// — the embedded default of tools/demo and most tests.
//
//   formation_sim CONFIG [--inproc] [--log FILE] [--duration S] [--seed N]
//                 [--realtime] [--lcm-url URL] [--quiet] [--wait-nodes S] [--frames raw|jpeg]
//                 [--log-frames raw|jpeg|none] [--log-channels REGEX]
//                 [--metrics FILE] [--vary-start X_M,Y_M,THETA_DEG] [--corruption F]
//                 [--view] [--view-snapshot FILE.png] [--threads per_agent|pool] [--pool-threads N]
//
// --metrics FILE: the run's metrics JSON (report/run_metrics.h, the same as
// formation_report --json of its log) without a log: a RunLogCollector keeps
// what the report needs in memory and the metrics are computed at the end
// with the scenario's report options (after --duration, --seed, --vary-start).
//
// --vary-start X,Y,THETA (the initial conditions of the paper's Remark 6):
// every follower (robot 2 … n; the leader keeps its start, which anchors its
// reference g(t) and so where the scenario's obstacles are met — a leader
// moved 0.3 m and 30° drives its open-loop path into the box) starts at its
// config pose plus offsets drawn uniformly in
// [−X, X) m, [−Y, Y) m and [−THETA, THETA) degrees. The draws come from
// std::mt19937_64 seeded with (the run's seed) XOR kVaryStartSalt, in the
// config's robot order, x then y then θ per robot, each as
// (2 · (g() >> 11) · 2⁻⁵³ − 1) · bound: the same seed gives the same starts on
// every platform. A draw whose footprint comes within kStartClearance of a
// truck already placed or of an obstacle or object (their polygons and the
// overlap test of report/collision_counter.h) is drawn again (trucks
// 0.1 m apart bumper to bumper, as in Figs. 16–17, overlap for most offsets
// of 0.3 m); no clear draw in kStartDraws is a bad argument (exit 2). The drawn starts are printed (unless --quiet) and are the
// ones the run's SIM.RUN_INFO config_text does not hold (it is the file as
// given): formation_report on such a log computes an object's path from the
// file's starts, --metrics from the drawn ones.
//
// --corruption F (F in [0, 1]) replaces the config's sensing.corruption_fraction
// for this run: the share of frames the simulated analog link corrupts (§VI:
// 15–20 % in the paper's runs). Like the drawn starts, it is not in the
// logged config text; the frame counts of the metrics come from the truth.
//
// Exit codes: 0 the run reached its duration (or SIGINT/SIGTERM), 1 an agent
// failed, 2 bad arguments or config.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli/command_line.h"
#include "cli/live_view_window.h"
#include "cli/thread_selection.h"
#include "omniform/agents/bus.h"
#include "omniform/agents/clock.h"
#include "omniform/agents/executor.h"
#include "omniform/agents/log_recorder.h"
#include "omniform/agents/process.h"
#include "omniform/config/scenario_config.h"
#include "omniform/nodes/robot_node.h"
#include "omniform/nodes/run_watchers.h"
#include "omniform/report/collision_counter.h"
#include "omniform/report/run_log_collector.h"
#include "omniform/report/run_metrics.h"
#include "omniform/report/run_series.h"
#include "omniform/sim/omni_renderer.h"
#include "omniform/sim/simulator_agent.h"

namespace {

const char* kKeys =
    "{@config   |        | scenario YAML (see configs/README.md)}"
    "{inproc    | false  | also run every robot's node in this process over memq://}"
    "{log       |        | record every channel to this LCM log file}"
    "{log-frames |       | raw (default): the log keeps the camera frames R<i>.IMAGE as they travelled; jpeg: JPEG-encoded at quality 90 by the recorder's thread (about a ninth of raw; replay then perceives the decoded images); none: every channel but those (a log a few MB long, for the report)}"
    "{log-channels |     | only the channels matching this regex (as lcm-logger -c), combined with --log-frames}"
    "{duration  | -1     | simulated seconds (default: the config's run.duration_s)}"
    "{seed      | -1     | seed of every random source (default: the config's run.seed)}"
    "{realtime  | false  | step on the wall clock (default: lockstep)}"
    "{lcm-url   |        | LCM URL (default memq://, as formation_node's; without --inproc give the nodes' URL, e.g. udpm://239.255.76.67:7667?ttl=0)}"
    "{quiet     | false  | no progress line}"
    "{frames    |        | how R<i>.IMAGE travels: raw (YUYV) or jpeg (default: jpeg over udpm://, raw otherwise)}"
    "{wait-nodes | 30    | without --inproc: seconds to wait for every robot's formation_node (its heartbeat) before tick 0; 0: do not wait}"
    "{allow-missing-nodes | false | without --inproc: start even if some node's heartbeat did not come within --wait-nodes (default: exit 1)}"
    "{metrics   |        | write the run's metrics JSON (as formation_report --json) to this file, without a log}"
    "{vary-start |       | X_M,Y_M,THETA_DEG: draw each follower's start uniformly within +-X m, +-Y m, +-THETA deg of the config's, from the seed (Remark 6)}"
    "{corruption |       | F in [0, 1]: the fraction of corrupted frames (default: the config's sensing.corruption_fraction)}"
    "{view      | false  | show the run live in a window (formation_view's view, in this process; the run does not wait for it)}"
    "{view-snapshot |    | with --view: write the view's last image to this PNG at the end (and draw without a display)}";

/// Seeds the start-pose generator of --vary-start apart from the run's other
/// random sources ("START" in ASCII).
constexpr uint64_t kVaryStartSalt = 0x5354415254;
constexpr double kRadiansPerDegree = 3.14159265358979323846 / 180.0;

struct StartBounds {
  double x = 0.0;      // [m]
  double y = 0.0;      // [m]
  double theta = 0.0;  // [rad]
};

/// "X,Y,THETA_DEG": three finite numbers >= 0, nothing else; empty otherwise.
std::optional<StartBounds> ParseStartBounds(const std::string& text) {
  double values[3];
  const char* at = text.c_str();
  for (int k = 0; k < 3; ++k) {
    char* end = nullptr;
    values[k] = std::strtod(at, &end);
    if (end == at || !std::isfinite(values[k]) || values[k] < 0) return std::nullopt;
    at = end;
    if (k < 2) {
      if (*at != ',') return std::nullopt;
      ++at;
    }
  }
  if (*at != '\0') return std::nullopt;
  return StartBounds{values[0], values[1], values[2] * kRadiansPerDegree};
}

/// A fraction in [0, 1] written in full ("0.4", not "0.4x", "nan" or "2"); empty otherwise.
std::optional<double> ParseFraction(const std::string& text) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end == text.c_str() || *end != '\0' || !(value >= 0.0 && value <= 1.0)) return std::nullopt;
  return value;
}

/// Moves every robot's start within `bounds`, from a generator seeded by `seed`
/// (see the top of this file).
// A drawn start must leave this much between a truck and anything else: a
// start in contact (or overlapping, which Box2D resolves by a kick) is no
// initial condition of Remark 6.
constexpr double kStartClearance = 0.05;  // [m]
constexpr int kStartDraws = 1000;

/// False when some follower could not be placed clear in kStartDraws draws.
bool VaryStarts(const StartBounds& bounds, int64_t seed, omniform::config::ScenarioConfig* scenario) {
  std::mt19937_64 generator(static_cast<uint64_t>(seed) ^ kVaryStartSalt);
  const auto offset = [&generator](double bound) {
    const double unit = static_cast<double>(generator() >> 11) * 0x1.0p-53;  // [0, 1)
    return (2.0 * unit - 1.0) * bound;
  };
  // What a start must keep clear of, as the report's collision counter sees
  // it: the obstacles, the movable objects, the trucks already placed. The
  // candidate's footprint is grown by the clearance on every side.
  using Polygon = std::vector<omniform::controllers::BodyPoint>;
  using omniform::report::CollisionCounter;
  std::vector<Polygon> placed;
  for (const auto& obstacle : scenario->obstacles) placed.push_back(CollisionCounter::ObstaclePolygon(obstacle));
  for (const auto& object : scenario->objects) {
    omniform::config::ObstacleConfig box;
    box.x = object.x;
    box.y = object.y;
    box.theta = object.theta;
    box.length = object.length;
    box.width = object.width;
    placed.push_back(CollisionCounter::ObstaclePolygon(box));
  }
  const auto footprint = [](const omniform::config::RobotConfig& robot, const omniform::config::Pose2& at,
                            double grow) {
    omniform::config::ObstacleConfig box;
    box.x = at.x;
    box.y = at.y;
    box.theta = at.theta;
    box.length = robot.truck.length + 2 * grow;
    box.width = robot.truck.width + 2 * grow;
    return CollisionCounter::ObstaclePolygon(box);
  };
  for (const auto& robot : scenario->robots) {
    if (robot.id == 1) placed.push_back(footprint(robot, robot.start, 0.0));
  }
  for (auto& robot : scenario->robots) {
    if (robot.id == 1) continue;  // the leader: see the header comment
    bool clear = false;
    omniform::config::Pose2 drawn = robot.start;
    for (int draw = 0; draw < kStartDraws && !clear; ++draw) {
      drawn = robot.start;
      drawn.x += offset(bounds.x);
      drawn.y += offset(bounds.y);
      drawn.theta += offset(bounds.theta);
      const Polygon mine = footprint(robot, drawn, kStartClearance);
      clear = std::none_of(placed.begin(), placed.end(), [&](const Polygon& other) {
        return omniform::report::ConvexPolygonsOverlap(mine, other);
      });
    }
    if (!clear) return false;
    robot.start = drawn;
    placed.push_back(footprint(robot, drawn, 0.0));
  }
  return true;
}

// Frames over udpm:// travel JPEG-encoded so that one frame fits one datagram (DESIGN.md).
void EncodeJpeg(omniform_msgs::frame_t* frame) {
  if (frame->size == 0 || frame->format != omniform_msgs::frame_t::FORMAT_YUYV) return;
  const cv::Mat yuyv(frame->height, frame->width, CV_8UC2, frame->data.data());
  cv::Mat bgr;
  cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
  std::vector<uint8_t> jpeg;
  cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90});
  frame->data = std::move(jpeg);
  frame->size = static_cast<int32_t>(frame->data.size());
  frame->format = omniform_msgs::frame_t::FORMAT_JPEG;
}

// SIM.RUN_INFO, once before the first tick: makes a log self-contained.
void PublishRunInfo(omniform::agents::Bus& bus, const omniform::config::ScenarioConfig& scenario,
                    const std::string& config_path, const std::string& url, bool inproc, int8_t frame_format) {
  omniform_msgs::run_info_t info{};
  info.utime = 0;
  info.scenario = scenario.name;
  info.config_path = config_path;
  std::ifstream file(config_path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  info.config_text = text.str();
  info.seed = scenario.run.seed;
  info.duration_s = scenario.run.duration;
  info.time_mode = omniform::config::ToString(scenario.run.time_mode);
  info.lcm_url = url;
  info.inproc = inproc;
  info.frame_format = frame_format;
  bus.Publish(omniform::messages::kSimRunInfoChannel, info);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace omniform;
  agents::BlockTerminationSignals();
  cli::CommandLine command_line(argc, argv, std::string(kKeys) + cli::kThreadKeys,
                                "formation_sim: the Box2D simulator and catadioptric renderer of omniform. Usage: "
                                "formation_sim CONFIG [options]");
  if (!command_line.Ok()) return command_line.ExitCode();
  const std::string config_path = command_line.Positional(0);
  if (config_path.empty()) {
    std::fprintf(stderr, "formation_sim: a CONFIG file is required (see --help)\n");
    return cli::kExitBadInput;
  }
  const bool inproc = command_line.Get<bool>("inproc");
  const bool quiet = command_line.Get<bool>("quiet");
  config::ScenarioConfig scenario;
  try {
    scenario = config::LoadScenarioConfig(config_path);
    // -1 (the default) keeps the config's duration; anything else must be > 0.
    const double duration = command_line.Get<double>("duration");
    if (command_line.Given("duration") && !(duration > 0)) {
      std::fprintf(stderr, "formation_sim: --duration %g: expected seconds > 0\n", duration);
      return cli::kExitBadInput;
    }
    if (command_line.Given("duration")) scenario.run.duration = duration;
    if (command_line.Given("seed")) {
      const double seed = command_line.Get<double>("seed");
      if (!(seed >= 0) || seed != std::floor(seed) || seed > 2147483647.0) {
        std::fprintf(stderr, "formation_sim: --seed %s: expected an integer >= 0\n",
                     command_line.Get<std::string>("seed").c_str());
        return cli::kExitBadInput;
      }
      scenario.run.seed = static_cast<int>(seed);
    }
    if (command_line.Get<bool>("realtime")) scenario.run.time_mode = config::TimeMode::kRealtime;
    if (!cli::ApplyThreadOptions("formation_sim", command_line, &scenario.run)) return cli::kExitBadInput;
    if (command_line.Has("corruption")) {
      const std::string text = command_line.Get<std::string>("corruption");
      const std::optional<double> fraction = ParseFraction(text);
      if (!fraction) {
        std::fprintf(stderr, "formation_sim: --corruption %s: expected a fraction in [0, 1]\n", text.c_str());
        return cli::kExitBadInput;
      }
      if (!quiet) {
        std::fprintf(stderr,
                     "formation_sim: --corruption %s: sensing.corruption_fraction %g instead of the config's %g\n",
                     text.c_str(), *fraction, scenario.sensing.corruption_fraction);
      }
      scenario.sensing.corruption_fraction = *fraction;
    }
    if (command_line.Has("vary-start")) {
      const std::string text = command_line.Get<std::string>("vary-start");
      const std::optional<StartBounds> bounds = ParseStartBounds(text);
      if (!bounds) {
        std::fprintf(stderr, "formation_sim: --vary-start %s: expected X_M,Y_M,THETA_DEG, three numbers >= 0\n",
                     text.c_str());
        return cli::kExitBadInput;
      }
      if (!VaryStarts(*bounds, scenario.run.seed, &scenario)) {
        std::fprintf(stderr,
                     "formation_sim: --vary-start %s: no start %.2f m clear of the other trucks and the obstacles "
                     "in %d draws for some follower\n",
                     text.c_str(), kStartClearance, kStartDraws);
        return cli::kExitBadInput;
      }
      if (!quiet) {
        std::fprintf(stderr, "formation_sim: --vary-start %s, seed %d: starts", text.c_str(), scenario.run.seed);
        for (const auto& robot : scenario.robots) {
          std::fprintf(stderr, " R%d (%.4f m, %.4f m, %.3f deg)", robot.id, robot.start.x, robot.start.y,
                       robot.start.theta / kRadiansPerDegree);
        }
        std::fprintf(stderr, "\n");
      }
    }
    config::ValidateScenarioConfig(scenario);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return cli::kExitBadInput;
  }
  std::string url = command_line.Get<std::string>("lcm-url");
  // One default for the simulator and formation_node: memq://, which sends
  // nothing onto any network. It reaches no other process, so a run whose
  // nodes live elsewhere must name their URL.
  if (url.empty()) url = "memq://";
  if (!inproc && url.rfind("memq://", 0) == 0) {
    std::fprintf(stderr,
                 "formation_sim: without --inproc the robots' nodes run in other processes, which %s does not "
                 "reach: give their --lcm-url (e.g. 'udpm://239.255.76.67:7667?ttl=0') or run them here with --inproc\n",
                 url.c_str());
    return cli::kExitBadInput;
  }
  std::string frames = command_line.Get<std::string>("frames");
  if (frames.empty()) frames = url.rfind("udpm://", 0) == 0 ? "jpeg" : "raw";
  if (frames != "raw" && frames != "jpeg") {
    std::fprintf(stderr, "formation_sim: --frames %s: expected raw or jpeg\n", frames.c_str());
    return cli::kExitBadInput;
  }
  const bool jpeg = frames == "jpeg";
  const std::string log_frames = command_line.Has("log-frames") ? command_line.Get<std::string>("log-frames") : "raw";
  if (log_frames != "raw" && log_frames != "jpeg" && log_frames != "none") {
    std::fprintf(stderr, "formation_sim: --log-frames %s: expected raw, jpeg or none\n", log_frames.c_str());
    return cli::kExitBadInput;
  }
  if ((command_line.Has("log-frames") || command_line.Has("log-channels")) && !command_line.Has("log")) {
    std::fprintf(stderr, "formation_sim: --log-frames and --log-channels need --log FILE\n");
    return cli::kExitBadInput;
  }

  std::unique_ptr<agents::Bus> bus;
  try {
    bus = std::make_unique<agents::Bus>(url);
  } catch (const agents::BusError& e) {
    std::fprintf(stderr, "formation_sim: --lcm-url: %s\n", e.what());
    return cli::kExitBadInput;
  }
  agents::WallClock wall_clock;
  agents::SimulatedClock sim_clock;
  bus->DriveClock(&sim_clock);

  std::unique_ptr<agents::LogRecorder> recorder;
  if (command_line.Has("log")) {
    try {
      // --log-frames none: a negative look-ahead on the frame channels (the
      // Bus's and LCM's channel regexes are matched whole).
      agents::LogRecorderParams params;
      params.channels = command_line.Has("log-channels") ? command_line.Get<std::string>("log-channels") : ".*";
      if (log_frames == "none") params.channels = "(?!R[0-9]+\\.IMAGE$)(" + params.channels + ")";
      // --log-frames jpeg: encoded on the recorder's thread, not the
      // simulator's (log_recorder.h); frames the bus carries as JPEG already
      // (--frames jpeg) are written as they are.
      if (log_frames == "jpeg") params.frames = agents::LogFrames::kJpeg;
      recorder = std::make_unique<agents::LogRecorder>(*bus, wall_clock, command_line.Get<std::string>("log"), params);
    } catch (const agents::BusError& e) {
      std::fprintf(stderr, "formation_sim: --log: %s\n", e.what());
      return cli::kExitBadInput;
    }
  }
  std::unique_ptr<report::RunLogCollector> collector;
  const std::string metrics_path = command_line.Has("metrics") ? command_line.Get<std::string>("metrics") : "";
  if (!metrics_path.empty()) {
    // Fail now, not after the run, when the file cannot be written.
    if (!std::ofstream(metrics_path)) {
      std::fprintf(stderr, "formation_sim: --metrics %s: cannot be written\n", metrics_path.c_str());
      return cli::kExitBadInput;
    }
    std::vector<int> ids;
    for (const auto& robot : scenario.robots) ids.push_back(robot.id);
    collector = std::make_unique<report::RunLogCollector>(*bus, wall_clock, ids);
  }
  // --view: the live view, a live object on this bus that never holds the run up (cli/live_view_window.h).
  std::unique_ptr<cli::LiveViewWindow> view;
  if (command_line.Get<bool>("view") || command_line.Has("view-snapshot")) {
    try {
      view = cli::MakeScenarioLiveView(*bus, wall_clock, scenario,
                                       command_line.Has("view-snapshot") ? command_line.Get<std::string>("view-snapshot") : "");
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "formation_sim: %s\n", e.what());
      return cli::kExitBadInput;
    }
  }
  // --log-frames jpeg in lockstep: the run waits for the log's encoders when
  // they fall behind (log_recorder.h), so that no frame is logged raw; in
  // real time it does not wait (a frame the encoders have no room for is
  // logged raw).
  agents::LogRecorder* paced_by =
      recorder && log_frames == "jpeg" && scenario.run.time_mode == config::TimeMode::kLockstep ? recorder.get()
                                                                                               : nullptr;
  // run.threads: pool — the robots' agents share a fixed pool of workers
  // (DESIGN.md "Live objects"); the simulator, recorder and watchers keep
  // threads of their own: the simulator paces the lockstep, and its frames'
  // rendering holds its thread for most of a tick. Declared before the nodes,
  // so that it goes after them.
  std::unique_ptr<agents::Executor> executor;
  if (inproc && scenario.run.threads == config::ThreadMode::kPool) {
    executor = std::make_unique<agents::Executor>(
        scenario.run.pool_threads > 0 ? scenario.run.pool_threads : agents::Executor::DefaultThreads());
  }
  std::vector<std::unique_ptr<nodes::RobotNode>> robot_nodes;
  std::unique_ptr<sim::OmniRenderer> renderer;
  std::unique_ptr<sim::SimulatorAgent> simulator;
  try {
    // Geometric sensing renders nothing (the simulator senses from its truth).
    if (scenario.sensing.mode == config::SensingMode::kRendered) renderer = std::make_unique<sim::OmniRenderer>(scenario);
    if (inproc) {
      for (int r = 1; r <= static_cast<int>(scenario.robots.size()); ++r) {
        nodes::RobotNodeOptions node_options;
        node_options.executor = executor.get();
        robot_nodes.push_back(
            std::make_unique<nodes::RobotNode>(*bus, sim_clock, wall_clock, scenario, r, node_options));
      }
    }
    sim::OmniRenderer* render = renderer.get();
    sim::FrameRenderer draw;
    if (render != nullptr) {
      draw = [render, jpeg, paced_by](int robot, const sim::SimWorld& world, omniform_msgs::frame_t* frame) -> int8_t {
        if (paced_by) paced_by->AwaitEncoderRoom();
        const sim::RenderResult result = render->Render(robot, world, world.steps(), frame);
        if (jpeg) EncodeJpeg(frame);
        return sim::FrameCorruptionCode(result.corruption);
      };
    }
    simulator = std::make_unique<sim::SimulatorAgent>(*bus, wall_clock, scenario, std::move(draw),
                                                      [] { agents::RequestExit(0, "finished"); });
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "formation_sim: %s: %s\n", config_path.c_str(), e.what());
    return cli::kExitBadInput;
  }

  const double wait_nodes = command_line.Get<double>("wait-nodes");
  if (!(wait_nodes >= 0)) {
    std::fprintf(stderr, "formation_sim: --wait-nodes %g: expected seconds >= 0\n", wait_nodes);
    return cli::kExitBadInput;
  }
  nodes::TeamPresence presence(*bus, wall_clock, static_cast<int>(scenario.robots.size()));
  nodes::ModeSwitchCounter mode_switches(*bus, wall_clock, static_cast<int>(scenario.robots.size()));
  bus->Start();
  if (recorder) recorder->Start();
  if (collector) collector->Start();
  if (view) view->StartThread();
  if (!inproc && wait_nodes > 0) {
    // Tick 0 goes out when every node listens: a frame published before a
    // node subscribed would be lost and, in lockstep, cost a deadline.
    presence.Start();
    const auto waiting_since = std::chrono::steady_clock::now();
    std::set<int> missing = presence.Missing();
    bool said = false;
    while (!missing.empty()) {
      if (!quiet && !said) {
        std::string list;
        for (int r : missing) list += (list.empty() ? "" : ", ") + std::to_string(r);
        std::fprintf(stderr, "formation_sim: waiting up to %.0f s for the nodes of robots %s (formation_node --robot I)\n",
                     wait_nodes, list.c_str());
        said = true;
      }
      if (const auto signal = agents::WaitForExitFor(0.05)) {
        std::fprintf(stderr, "formation_sim: stopped (%s) while waiting for the nodes\n", signal->reason.c_str());
        if (recorder) recorder->Stop();
        if (collector) collector->Stop();
        bus->Stop();
        return signal->exit_code;
      }
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - waiting_since).count() > wait_nodes) {
        std::string list;
        for (int r : missing) list += (list.empty() ? "" : ", ") + std::to_string(r);
        if (!command_line.Get<bool>("allow-missing-nodes")) {
          std::fprintf(stderr,
                       "formation_sim: no heartbeat from robots %s within %g s on %s: nothing would answer their "
                       "frames (start formation_node --robot I --lcm-url with the same URL, or pass "
                       "--allow-missing-nodes)\n",
                       list.c_str(), wait_nodes, url.c_str());
          presence.Stop();
          if (recorder) recorder->Stop();
          if (collector) collector->Stop();
          bus->Stop();
          return cli::kExitRunFailed;
        }
        std::fprintf(stderr, "formation_sim: no heartbeat from robots %s within %g s; starting without them\n",
                     list.c_str(), wait_nodes);
        break;
      }
      missing = presence.Missing();
    }
    presence.Stop();
  }
  PublishRunInfo(*bus, scenario, config_path, url, inproc,
                 jpeg ? omniform_msgs::frame_t::FORMAT_JPEG : omniform_msgs::frame_t::FORMAT_YUYV);
  mode_switches.Start();
  for (auto& node : robot_nodes) node->Start();
  simulator->Start();
  if (!quiet) {
    const std::string threads =
        executor ? ", their agents on a pool of " + std::to_string(executor->threads()) + " threads" : "";
    std::fprintf(stderr, "formation_sim: '%s', %zu robots, %.1f s simulated, %s, %s%s%s\n", scenario.name.c_str(),
                 scenario.robots.size(), scenario.run.duration, config::ToString(scenario.run.time_mode).c_str(),
                 url.c_str(), inproc ? ", every node in this process" : "", threads.c_str());
  }
  // Progress every 2 s of wall time until the run ends or a signal comes.
  agents::ExitRequest request;
  for (;;) {
    if (const auto done = agents::WaitForExitFor(2.0)) {
      request = *done;
      break;
    }
    if (!quiet) {
      const sim::SimulatorStats stats = simulator->stats();
      std::fprintf(stderr, "formation_sim: t = %6.1f s of %.1f  real-time factor %5.1f  frames %lld  mode switches %llu\n",
                   static_cast<double>(stats.ticks) * scenario.run.control_period, scenario.run.duration,
                   stats.real_time_factor,
                   static_cast<long long>(stats.ticks) * static_cast<long long>(scenario.robots.size()),
                   static_cast<unsigned long long>(mode_switches.switches()));
    }
  }
  // Producers first: the simulator, then the robots, then the recorder.
  simulator->Stop();
  // What the last tick published reaches its handlers before the robots
  // stop (Stop drops what is queued): in lockstep only the commands are
  // awaited, so a team localizer's last estimate would otherwise depend on
  // the machine's load. Rounds over the nodes: one robot's agents feed
  // another's (the team observations), later in the order.
  {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    bool drained = true;
    for (int round = 0; round < 3; ++round) {
      for (auto& node : robot_nodes) drained = node->Drain(deadline) && drained;
    }
    if (!drained && !quiet) {
      std::fprintf(stderr, "formation_sim: the robots' last messages were not all handled within 5 s\n");
    }
  }
  for (auto& node : robot_nodes) node->Stop();
  mode_switches.Stop();
  uint64_t handler_errors = simulator->handler_errors();
  for (const auto& node : robot_nodes) handler_errors += node->HandlerErrors();
  if (recorder) {
    if (!recorder->Drain()) std::fprintf(stderr, "formation_sim: --log: the log's last messages could not be written in time\n");
    recorder->Stop();
  }
  bool metrics_complete = true;
  if (collector) {
    metrics_complete = collector->Drain();
    collector->Stop();
  }
  const bool view_written = !view || view->Stop();
  if (view && !quiet) std::fprintf(stderr, "formation_sim: %s\n", view->Summary().c_str());
  bus->Stop();
  const sim::SimulatorStats stats = simulator->stats();
  uint64_t missed = 0;
  for (uint64_t m : stats.missed_commands) missed += m;
  std::string lost;
  for (size_t i = 0; i < stats.lost.size(); ++i) {
    if (stats.lost[i]) lost += (lost.empty() ? "" : ", ") + std::to_string(i + 1);
  }
  if (!quiet) {
    std::fprintf(stderr,
                 "formation_sim: stopped (%s) at t = %.2f s: %lld ticks, real-time factor %.1f, %llu missed commands, "
                 "%llu stale commands, %llu mode switches, %llu handler errors, %llu malformed messages rejected",
                 request.reason.c_str(), static_cast<double>(stats.ticks) * scenario.run.control_period,
                 static_cast<long long>(stats.ticks), stats.real_time_factor, static_cast<unsigned long long>(missed),
                 static_cast<unsigned long long>(stats.stale_commands),
                 static_cast<unsigned long long>(mode_switches.switches()),
                 static_cast<unsigned long long>(handler_errors),
                 static_cast<unsigned long long>(bus->decode_counters().TotalRejected()));
    if (!lost.empty()) std::fprintf(stderr, "; lost robots: %s", lost.c_str());
    if (scenario.run.time_mode == config::TimeMode::kRealtime) {
      // docs/DESIGN.md "Time": real-time steps fall on start + k·period; a step a whole period late gives its lateness up.
      std::fprintf(stderr, "; realtime: %llu overruns (%.2f s given up), latest step %.1f ms late",
                   static_cast<unsigned long long>(stats.realtime_overruns), stats.realtime_dropped_lateness_s,
                   1e3 * stats.realtime_max_lateness_s);
    }
    if (recorder) {
      std::fprintf(stderr, "; log %s: %llu messages, %llu dropped", recorder->path().c_str(),
                   static_cast<unsigned long long>(recorder->written()),
                   static_cast<unsigned long long>(recorder->dropped()));
      if (log_frames == "jpeg") {
        std::fprintf(stderr, ", %llu frames JPEG-encoded (quality %d), %llu logged raw (the encoders behind)",
                     static_cast<unsigned long long>(recorder->frames_encoded()), agents::kLogJpegQuality,
                     static_cast<unsigned long long>(recorder->frames_written_raw()));
      }
    }
    std::fprintf(stderr, "\n");
  }
  int exit_code = request.exit_code;
  if (!view_written) {
    std::fprintf(stderr, "formation_sim: --view-snapshot: cannot be written\n");
    exit_code = cli::kExitRunFailed;
  }
  if (collector) {
    if (!metrics_complete) std::fprintf(stderr, "formation_sim: --metrics: the last messages could not be taken in time\n");
    const report::ReportOptions options = report::ReportOptionsFromConfig(scenario);
    const report::RunSeries series = report::BuildRunSeries(collector->log(), options.d);
    const report::RunMetrics metrics = report::ComputeRunMetrics(collector->log(), series, options);
    if (!report::WriteMetricsJson(metrics, metrics_path)) {
      std::fprintf(stderr, "formation_sim: --metrics %s: cannot be written\n", metrics_path.c_str());
      exit_code = cli::kExitRunFailed;
    } else if (!quiet) {
      std::fprintf(stderr, "formation_sim: metrics %s: %s\n", metrics_path.c_str(),
                   metrics.success ? metrics.verdict.c_str() : "no verdict (no truth)");
    }
  }
  return exit_code;
}
