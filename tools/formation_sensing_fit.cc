// formation_sensing_fit LOG: measures the rendered vision pipeline's errors
// in a run's log against the truth, fits the geometric sensor's noise model
// to them (sim::SensingFitter) and prints it, or writes it into a scenario
// file (DESIGN.md "Geometric sensing").
//
//   formation_sensing_fit LOG [--config YAML] [--out FILE | --print] [--json FILE]
//
// LOG is a rendered run's log (formation_sim --log; sensing.mode rendered):
// R<i>.DETECTIONS, R<i>.OBSTACLE, R<i>.POSE_TRUTH and SIM.OBJECT_TRUTH of
// every tick. The truth a detection is compared with is what the geometric
// sensor itself computes, without noise, from the tick's truth — so the
// fitted model is the difference between the two sensings, and the run's
// scenario (--config, default the config logged on SIM.RUN_INFO) gives the
// geometry. --out writes the scenario file (--config's, else the logged
// text) with `sensing: geometric:` set to the fit (sim::WriteGeometricSensing;
// FILE may be the config itself); --print prints that line. The table of the
// bins and the counts go to stdout; --json writes them too.
//
// Exit codes: 0 done; 1 the log holds no detection to fit; 2 bad arguments,
// an unreadable log or config.
#include <lcm/lcm-cpp.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli/command_line.h"
#include "omniform/config/scenario_config.h"
#include "omniform/messages/guarded_decode.h"
#include "omniform/messages/messages.h"
#include "omniform/report/log_event_walker.h"
#include "omniform/sim/geometric_sensor.h"
#include "omniform/sim/sensing_fit.h"

namespace {

using namespace omniform;

constexpr double kDegreesPerRadian = 57.29577951308232;
constexpr double kTruthRange = 20.0;  // [m]

struct Tick {
  std::map<int, controllers::Pose> robots;
  std::map<int, controllers::Pose> objects;
  std::map<int, omniform_msgs::detections_t> detections;
  std::map<int, omniform_msgs::obstacle_t> obstacles;
};

std::string ReadFile(const std::string& path, bool* ok) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  *ok = static_cast<bool>(in) || in.eof();
  return text.str();
}

}  // namespace

int main(int argc, char** argv) {
  cli::CommandLine command_line(
      argc, argv,
      "{help h usage ? |      | print this message }"
      "{config         |      | the run's scenario YAML (default: the config text logged on SIM.RUN_INFO) }"
      "{out            |      | write the scenario with sensing.geometric set to the fit to this file }"
      "{print          | false | print the sensing.geometric line }"
      "{json           |      | write the fit (model, bins, counts) to this JSON file }"
      "{@log           |      | a rendered run's LCM log (formation_sim --log FILE) }",
      "formation_sensing_fit: the geometric sensor's noise model, fitted to a rendered run's log (omniform). Usage: "
      "formation_sensing_fit LOG [--config YAML] [--out FILE | --print] [--json FILE]");
  if (!command_line.Ok()) return command_line.ExitCode();
  const std::string log_path = command_line.Positional(0);
  if (log_path.empty()) {
    std::fprintf(stderr, "formation_sensing_fit: a log is needed (formation_sensing_fit LOG)\n");
    return cli::kExitBadInput;
  }

  std::map<int64_t, Tick> ticks;
  std::string logged_config;
  try {
    report::WalkLogEvents(log_path, [&](const lcm::LogEvent& event) {
      const std::string& channel = event.channel;
      if (channel == messages::kSimRunInfoChannel) {
        omniform_msgs::run_info_t info;
        if (logged_config.empty() &&
            messages::GuardedDecode(event.data, static_cast<size_t>(event.datalen), &info) ==
                messages::DecodeStatus::kOk) {
          logged_config = info.config_text;
        }
        return;
      }
      if (channel == messages::kSimObjectTruthChannel) {
        omniform_msgs::object_truth_t truth;
        if (messages::GuardedDecode(event.data, static_cast<size_t>(event.datalen), &truth) ==
            messages::DecodeStatus::kOk) {
          ticks[truth.tick].objects[truth.object] = {truth.x, truth.y, truth.theta};
        }
        return;
      }
      int robot = 0;
      std::string suffix;
      if (!report::ParseRobotChannel(channel, &robot, &suffix)) return;
      if (suffix == messages::kPoseTruth) {
        omniform_msgs::pose_truth_t truth;
        if (messages::GuardedDecode(event.data, static_cast<size_t>(event.datalen), &truth) ==
            messages::DecodeStatus::kOk) {
          ticks[truth.tick].robots[robot] = {truth.x, truth.y, truth.theta};
        }
      } else if (suffix == messages::kDetections) {
        omniform_msgs::detections_t d;
        if (messages::GuardedDecode(event.data, static_cast<size_t>(event.datalen), &d) ==
            messages::DecodeStatus::kOk) {
          ticks[d.tick].detections[robot] = d;
        }
      } else if (suffix == messages::kObstacle) {
        omniform_msgs::obstacle_t o;
        if (messages::GuardedDecode(event.data, static_cast<size_t>(event.datalen), &o) ==
            messages::DecodeStatus::kOk) {
          ticks[o.tick].obstacles[robot] = o;
        }
      }
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "formation_sensing_fit: %s: %s\n", log_path.c_str(), e.what());
    return cli::kExitBadInput;
  }

  const std::string config_path = command_line.Get<std::string>("config");
  std::string config_text = logged_config;
  if (!config_path.empty()) {
    bool ok = false;
    config_text = ReadFile(config_path, &ok);
    if (!ok) {
      std::fprintf(stderr, "formation_sensing_fit: cannot read %s\n", config_path.c_str());
      return cli::kExitBadInput;
    }
  }
  if (config_text.empty()) {
    std::fprintf(stderr, "formation_sensing_fit: %s has no SIM.RUN_INFO with the config: give --config\n",
                 log_path.c_str());
    return cli::kExitBadInput;
  }
  config::ScenarioConfig scenario;
  try {
    scenario = config::LoadScenarioConfigFromString(config_text, config_path.empty() ? log_path : config_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "formation_sensing_fit: %s\n", e.what());
    return cli::kExitBadInput;
  }
  if (scenario.sensing.mode != config::SensingMode::kRendered) {
    std::fprintf(stderr, "formation_sensing_fit: %s is a geometric run: the model is fitted to rendered ones\n",
                 log_path.c_str());
    return cli::kExitBadInput;
  }

  // The truth's view out to far beyond any camera's reach: the fit finds
  // where the rendered detections end (SensingFitter).
  config::ScenarioConfig truth_scenario = scenario;
  truth_scenario.sensing.geometric.max_range = kTruthRange;
  sim::GeometricSensor sensor(truth_scenario);
  sim::SensingFitter fitter;
  const size_t n = scenario.robots.size();
  for (const auto& [tick, at] : ticks) {
    if (at.robots.size() != n || at.objects.size() != scenario.objects.size() || at.detections.empty()) continue;
    sim::SensedWorld world;
    for (const auto& [robot, pose] : at.robots) world.robots.push_back(pose);
    for (const auto& [object, pose] : at.objects) world.objects.push_back(pose);
    sensor.Update(world);
    for (const auto& [robot, measured] : at.detections) {
      if (measured.frame_rejected || robot < 1 || robot > static_cast<int>(n)) continue;
      omniform_msgs::detections_t truth;
      omniform_msgs::obstacle_t truth_obstacle{};
      sensor.Sense(robot, tick, &truth, &truth_obstacle, /*noise=*/false);
      for (const omniform_msgs::detection_t& t : truth.detections) {
        const omniform_msgs::detection_t* found = nullptr;
        for (const omniform_msgs::detection_t& m : measured.detections) {
          if (m.teammate == t.teammate) found = &m;
        }
        fitter.AddInView(t.range, found != nullptr);
        if (found != nullptr) fitter.AddDetection(t.range, controllers::WrapAngle(found->bearing - t.bearing), found->range - t.range);
      }
      const auto obstacle = at.obstacles.find(robot);
      if (obstacle != at.obstacles.end() && obstacle->second.valid && truth_obstacle.valid) {
        fitter.AddObstacle(obstacle->second.distance - truth_obstacle.distance);
      }
    }
  }
  const sim::SensingFit fit = fitter.Fit(scenario.sensing.geometric);
  std::printf("formation_sensing_fit: %d detections of %d teammates in view (detected %.4f), %d obstacle readings\n",
              fit.detections, fit.in_view, fit.params.detection_probability, fit.obstacle_samples);
  std::printf("%8s %8s %16s %16s %14s %14s\n", "range_m", "samples", "bearing_sd_deg", "bearing_bias_deg",
              "range_sd_m", "range_bias_m");
  for (const sim::SensingFitBin& bin : fit.bins) {
    std::printf("%8.3f %8d %16.4f %16.4f %14.5f %14.5f\n", bin.range, bin.samples,
                bin.bearing_sigma * kDegreesPerRadian, bin.bearing_bias * kDegreesPerRadian, bin.range_sigma,
                bin.range_bias);
  }
  std::printf("camera reach: max_range %.2f m\n", fit.params.max_range);
  std::printf("model: bearing_sigma_deg [%.5g, %.5g] (+ per m), range_sigma [%.5g, %.5g] (+ per m^2), "
              "obstacle_sigma_m %.4g (bias %.4f m), farthest detection %.2f m\n",
              fit.params.bearing_sigma[0] * kDegreesPerRadian, fit.params.bearing_sigma[1] * kDegreesPerRadian,
              fit.params.range_sigma[0], fit.params.range_sigma[1], fit.params.obstacle_sigma, fit.obstacle_bias,
              fit.max_detected_range);

  const std::string json_path = command_line.Get<std::string>("json");
  if (!json_path.empty()) {
    cv::FileStorage out(json_path, cv::FileStorage::WRITE | cv::FileStorage::FORMAT_JSON);
    if (!out.isOpened()) {
      std::fprintf(stderr, "formation_sensing_fit: cannot write %s\n", json_path.c_str());
      return cli::kExitBadInput;
    }
    out << "log" << log_path << "detections" << fit.detections << "in_view" << fit.in_view << "detected"
        << fit.detected << "obstacle_samples" << fit.obstacle_samples;
    out << "bearing_sigma_deg" << std::vector<double>{fit.params.bearing_sigma[0] * kDegreesPerRadian,
                                                        fit.params.bearing_sigma[1] * kDegreesPerRadian};
    out << "range_sigma" << std::vector<double>{fit.params.range_sigma[0], fit.params.range_sigma[1]};
    out << "detection_probability" << fit.params.detection_probability << "obstacle_sigma_m"
        << fit.params.obstacle_sigma << "obstacle_bias_m" << fit.obstacle_bias << "max_detected_range_m"
        << fit.max_detected_range;
    out << "bins" << "[";
    for (const sim::SensingFitBin& bin : fit.bins) {
      out << "{" << "range_m" << bin.range << "samples" << bin.samples << "bearing_sigma_deg"
          << bin.bearing_sigma * kDegreesPerRadian << "range_sigma_m" << bin.range_sigma << "}";
    }
    out << "]";
  }
  if (fit.detections == 0) {
    std::fprintf(stderr, "formation_sensing_fit: %s: no detection to fit\n", log_path.c_str());
    return cli::kExitRunFailed;
  }
  std::string edited;
  try {
    edited = sim::WriteGeometricSensing(config_text, fit.params);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "formation_sensing_fit: %s: %s\n", config_path.empty() ? "the logged config" : config_path.c_str(),
                 e.what());
    return cli::kExitBadInput;
  }
  if (command_line.Get<bool>("print")) {
    const size_t at = edited.find("geometric: {");
    const size_t end = edited.find('\n', at);
    std::printf("%s\n", edited.substr(at, end - at).c_str());
  }
  const std::string out_path = command_line.Get<std::string>("out");
  if (!out_path.empty()) {
    try {
      config::LoadScenarioConfigFromString(edited, out_path);  // what is written must load
    } catch (const std::exception& e) {
      std::fprintf(stderr, "formation_sensing_fit: the edited config does not load: %s\n", e.what());
      return cli::kExitRunFailed;
    }
    std::ofstream out(out_path);
    out << edited;
    if (!out) {
      std::fprintf(stderr, "formation_sensing_fit: cannot write %s\n", out_path.c_str());
      return cli::kExitBadInput;
    }
    std::printf("formation_sensing_fit: wrote %s\n", out_path.c_str());
  }
  return cli::kExitOk;
}
