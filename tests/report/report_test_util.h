// Small LCM logs with known truth for the report's tests, written with
// lcm::LogFile from hand-made messages.
#pragma once

#include <lcm/lcm-cpp.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "omniform/controllers/relative_state.h"
#include "omniform/messages/messages.h"

namespace omniform::testing {

inline constexpr double kPi = 3.14159265358979323846;

/// Writes events to an LCM log; closed (flushed) by Close() or the destructor.
class TestLogWriter {
 public:
  explicit TestLogWriter(const std::string& path) : file_(std::make_unique<lcm::LogFile>(path, "w")) {}

  template <typename Message>
  void Add(const std::string& channel, const Message& message) {
    std::vector<uint8_t> bytes(static_cast<size_t>(message.getEncodedSize()));
    message.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
    AddRaw(channel, bytes);
  }

  void AddRaw(const std::string& channel, std::vector<uint8_t> bytes) {
    lcm::LogEvent event;
    event.eventnum = eventnum_++;
    event.timestamp = 1'700'000'000'000'000 + eventnum_;
    event.channel = channel;
    event.datalen = static_cast<int32_t>(bytes.size());
    event.data = bytes.data();
    file_->writeEvent(&event);
  }

  void Close() { file_.reset(); }

 private:
  std::unique_ptr<lcm::LogFile> file_;
  int64_t eventnum_ = 0;
};

/// R2 in `mode` during [start, end) s of a CircleRun (SB12C otherwise).
struct ModeEpisode {
  std::string mode;
  double start = 0.0;
  double end = 0.0;
};

/// R2 at separation `l` (truth) during [start, end) s of a CircleRun.
struct SeparationEpisode {
  double l = 0.6;
  double start = 0.0;
  double end = 0.0;
};

/// R2 at bearing `psi` [rad] (truth) during [start, end) s of a CircleRun.
struct BearingEpisode {
  double psi = kPi;
  double start = 0.0;
  double end = 0.0;
};

/// The paper's leader-following experiment (§VI-B.2, Figs. 16–17), made by
/// hand: R1 on a circle (0.4 m/s, radius 1.05 m), R2 placed by
/// FollowerPoseFromSeparationBearing at exactly (follower_l, follower_psi)
/// with R1's heading, ticks of 50 ms from t = 0.
struct CircleRunSpec {
  double duration = 20.0;          ///< [s] last tick at duration - 0.05
  double follower_l = 0.6;         ///< [m] truth
  double early_follower_l = 0.6;   ///< [m] truth before t = 5 s (a start-up transient)
  double follower_psi = kPi;       ///< [rad] truth
  double desired_l = 0.6;          ///< [m] TEAM.FORMATION
  double desired_psi = kPi;        ///< [rad]
  double estimate_scale = 1.05;    ///< l_est = scale · l (the estimate is 5 % long)
  double v_estimate_scale = 1.10;  ///< leader_v estimate = scale · truth
  double omega_estimate_scale = 0.90;
  double d = 0.1;
  int rejected_every = 5;          ///< every n-th R2.DETECTIONS has frame_rejected
  bool modes = true;               ///< R2: SB12C, but for `episodes`
  std::vector<ModeEpisode> episodes = {{"CollisionRecovery", 8.0, 10.0}};
  std::vector<SeparationEpisode> separation_episodes;  ///< override follower_l (later ones win)
  std::vector<BearingEpisode> bearing_episodes;        ///< override follower_psi (later ones win)
  /// TEAM.FORMATION again at these times [s], the same edges with seq + 1 each
  /// (a formation change), or with the same seq when `repeat_formation_seq`.
  std::vector<double> formation_changes;
  bool repeat_formation_seq = false;
  int8_t edge_controller = omniform_msgs::formation_edge_t::CONTROLLER_SBC;  ///< of the edge 1 → 2
  bool team_pose = true;           ///< triangulation (2 % long) before 10 s, pair-wise (4 %) after
  /// [start, end) [s] in which R2's truth speed is −0.2 m/s (it reverses).
  std::vector<std::pair<double, double>> reversing;
};

inline constexpr double kLeaderSpeed = 0.4, kLeaderRadius = 1.05, kTick = 0.05;

inline controllers::Pose LeaderPoseAt(double t) {
  const double omega = kLeaderSpeed / kLeaderRadius;
  const double phi = omega * t;
  return {kLeaderRadius * std::sin(phi), kLeaderRadius * (1 - std::cos(phi)), phi};
}

inline void WriteCircleRun(const std::string& path, const CircleRunSpec& spec = {}) {
  TestLogWriter log(path);
  const double omega = kLeaderSpeed / kLeaderRadius;
  const auto formation_at = [&](int64_t utime, int seq) {
    omniform_msgs::formation_t formation{};
    formation.utime = utime;
    formation.seq = seq;
    formation.shape = "column";
    formation.num_robots = 2;
    formation.shape_x = {0.0, -0.7};
    formation.shape_y = {0.0, 0.0};
    formation.num_edges = 1;
    formation.edges.resize(1);
    formation.edges[0].from_robot = 1;
    formation.edges[0].to_robot = 2;
    formation.edges[0].desired_l = spec.desired_l;
    formation.edges[0].desired_psi = spec.desired_psi;
    formation.edges[0].controller = spec.edge_controller;
    formation.scale = 1.0;
    log.Add(messages::kTeamFormationChannel, formation);
  };
  formation_at(0, 1);
  int formation_seq = 1;
  size_t next_change = 0;
  const int ticks = static_cast<int>(std::lround(spec.duration / kTick));
  std::string r2_mode;
  for (int k = 0; k < ticks; ++k) {
    const double t = k * kTick;
    const int64_t utime = static_cast<int64_t>(std::llround(t * 1e6));
    if (next_change < spec.formation_changes.size() && t >= spec.formation_changes[next_change] - 1e-9) {
      formation_at(utime, spec.repeat_formation_seq ? formation_seq : ++formation_seq);
      ++next_change;
    }
    double follower_l = t < 5.0 ? spec.early_follower_l : spec.follower_l;
    double follower_psi = spec.follower_psi;
    for (const SeparationEpisode& episode : spec.separation_episodes) {
      if (t >= episode.start - 1e-9 && t < episode.end - 1e-9) follower_l = episode.l;
    }
    for (const BearingEpisode& episode : spec.bearing_episodes) {
      if (t >= episode.start - 1e-9 && t < episode.end - 1e-9) follower_psi = episode.psi;
    }
    omniform_msgs::sim_clock_t clock{};
    clock.utime = utime;
    clock.tick = k;
    clock.real_time_factor = 3.0;
    clock.running = true;
    log.Add(messages::kSimClockChannel, clock);
    const controllers::Pose leader = LeaderPoseAt(t);
    const controllers::Pose follower =
        controllers::FollowerPoseFromSeparationBearing(
            leader, {follower_l, follower_psi, 0.0}, spec.d);
    for (int robot = 1; robot <= 2; ++robot) {
      const controllers::Pose& pose = robot == 1 ? leader : follower;
      omniform_msgs::pose_truth_t truth{};
      truth.utime = utime;
      truth.robot = robot;
      truth.tick = k;
      truth.x = pose.x;
      truth.y = pose.y;
      truth.theta = pose.theta;
      truth.v = kLeaderSpeed;
      for (const auto& [start, end] : spec.reversing) {
        if (robot == 2 && t >= start - 1e-9 && t < end - 1e-9) truth.v = -0.2;
      }
      truth.omega = omega;
      log.Add(messages::RobotChannel(robot, messages::kPoseTruth), truth);
      omniform_msgs::frame_t frame{};
      frame.utime = utime;
      frame.robot = robot;
      frame.tick = k;
      frame.width = 2;
      frame.height = 2;
      frame.format = omniform_msgs::frame_t::FORMAT_BGR;
      frame.size = 12;
      frame.data.assign(12, static_cast<uint8_t>(k));
      log.Add(messages::RobotChannel(robot, messages::kImage), frame);
      omniform_msgs::command_t command{};
      command.utime = utime;
      command.robot = robot;
      command.tick = k;
      command.seq = k;
      command.v = kLeaderSpeed;
      command.omega = omega;
      log.Add(messages::RobotChannel(robot, messages::kCommand), command);
    }
    omniform_msgs::detections_t detections{};
    detections.utime = utime;
    detections.robot = 2;
    detections.tick = k;
    detections.frame_rejected = spec.rejected_every > 0 && k % spec.rejected_every == 0;
    log.Add(messages::RobotChannel(2, messages::kDetections), detections);
    // The follower sees the leader from its centre; l_est = scale · l exactly
    // when the leader is straight ahead with the same heading (ψ = π, γ = 0).
    const controllers::SeparationBearingState truth_state =
        controllers::SeparationBearingFromPoses(leader, follower, spec.d);
    const double dx = leader.x - follower.x, dy = leader.y - follower.y;
    omniform_msgs::leader_estimate_t estimate{};
    estimate.utime = utime;
    estimate.robot = 2;
    estimate.leader = 1;
    estimate.tick = k;
    estimate.status = omniform_msgs::leader_estimate_t::STATUS_TRACKING;
    estimate.rho = std::hypot(dx, dy) + (spec.estimate_scale - 1.0) * truth_state.separation;
    estimate.beta = controllers::WrapAngle(std::atan2(dy, dx) - follower.theta);
    estimate.relative_heading = controllers::WrapAngle(leader.theta - follower.theta);
    estimate.leader_v = spec.v_estimate_scale * kLeaderSpeed;
    estimate.leader_omega = spec.omega_estimate_scale * omega;
    estimate.state_size = 0;
    log.Add(messages::RobotChannel(2, messages::kLeaderEstimate), estimate);
    if (spec.modes) {
      std::string mode = "SB12C";
      for (const ModeEpisode& episode : spec.episodes) {
        if (t >= episode.start - 1e-9 && t < episode.end - 1e-9) mode = episode.mode;
      }
      if (mode != r2_mode || k % 40 == 0) {  // repeats of the same mode are no switch
        omniform_msgs::mode_t m{};
        m.utime = utime;
        m.robot = 2;
        m.tick = k;
        m.mode = mode;
        m.previous = r2_mode.empty() ? "none" : r2_mode;
        m.guard = "test";
        log.Add(messages::RobotChannel(2, messages::kMode), m);
        r2_mode = mode;
      }
      if (k == 0) {
        omniform_msgs::mode_t m{};
        m.utime = utime;
        m.robot = 1;
        m.mode = "AutonNavig";
        m.previous = "none";
        m.guard = "start";
        log.Add(messages::RobotChannel(1, messages::kMode), m);
      }
    }
    if (spec.team_pose) {
      const bool triangulating = t < 10.0;
      const double range = std::hypot(dx, dy) * (triangulating ? 1.02 : 1.04);
      omniform_msgs::team_pose_t pose{};
      pose.utime = utime;
      pose.tick = k;
      pose.mode = triangulating ? omniform_msgs::team_pose_t::MODE_TRIANGULATION
                                : omniform_msgs::team_pose_t::MODE_PAIRWISE;
      pose.scale = 1.0;
      pose.num_robots = 2;
      pose.poses.resize(2);
      pose.poses[0] = {1, true, 0.0, 0.0, 0.0, 0.01};
      pose.poses[1] = {2, true, -range, 0.0, 0.0, 0.01};
      pose.visible = {{false, true}, {true, false}};
      log.Add(messages::kTeamPoseChannel, pose);
    }
  }
  log.Close();
}

/// What the simulator did to one robot's frame at one tick, and what the
/// vision said of it, for the frame counts (run_metrics.h).
struct FrameTick {
  int robot = 1;
  int64_t tick = 0;
  int8_t corruption = omniform_msgs::pose_truth_t::FRAME_CLEAN;  ///< FRAME_*
  bool rejected = false;  ///< R<i>.DETECTIONS frame_rejected (written unless FRAME_NONE)
};

/// POSE_TRUTH (robot at rest at x = robot) and DETECTIONS per FrameTick, ticks
/// of 50 ms; no R<i>.IMAGE, so that the counts can only come from the truth.
inline void WriteFramesRun(const std::string& path, const std::vector<FrameTick>& ticks) {
  TestLogWriter log(path);
  for (const FrameTick& f : ticks) {
    omniform_msgs::pose_truth_t truth{};
    truth.utime = f.tick * 50'000;
    truth.robot = f.robot;
    truth.tick = f.tick;
    truth.x = f.robot;
    truth.frame_corruption = f.corruption;
    log.Add(messages::RobotChannel(f.robot, messages::kPoseTruth), truth);
    if (f.corruption == omniform_msgs::pose_truth_t::FRAME_NONE) continue;
    omniform_msgs::detections_t detections{};
    detections.utime = truth.utime;
    detections.robot = f.robot;
    detections.tick = f.tick;
    detections.frame_rejected = f.rejected;
    log.Add(messages::RobotChannel(f.robot, messages::kDetections), detections);
  }
}

/// A YUV colour painted uniformly over a frame.
struct Yuv {
  uint8_t y = 128, u = 128, v = 128;
};

/// What R<i>.IMAGE carries in a LineRun.
enum class LineFrames { kNone, kYuyv, kBadJpeg, kTruncatedJpeg, kWrongSizeYuyv };

/// A box pushed along a line (§VI-B.4, made by hand): R1 drives +x from
/// (0, 0, 0) at `speed`; R2 (when robots = 2) 0.6 m behind it. One box
/// (object 0) starts at (box_x, 0): at rest until t = 2 s, then pushed along x
/// at `speed` while it swerves y(t) = box_swerve · sin(π t / duration); in
/// contact with a truck for t in [2, 16) s except [8, 9) s. Ticks of 50 ms.
struct LineRunSpec {
  double duration = 20.0;  ///< [s]
  double speed = 0.2;      ///< [m/s]
  int robots = 1;
  bool box = true;
  double box_x = 1.0;       ///< [m]
  double box_swerve = 0.1;  ///< [m]
  std::string run_info_config;  ///< non-empty: SIM.RUN_INFO with this config text
  std::vector<LineFrames> frames = {LineFrames::kNone, LineFrames::kNone};  ///< per robot
  std::vector<Yuv> colors = {{81, 90, 240}, {145, 54, 34}};  ///< per robot, for kYuyv
  int frame_width = 64, frame_height = 48;  ///< [px]
  double frames_until = 1e9;  ///< [s] no R<i>.IMAGE from this time on (a killed link)
};

/// The YUYV bytes of a uniformly coloured frame.
inline std::vector<uint8_t> UniformYuyv(int width, int height, Yuv color) {
  std::vector<uint8_t> data(static_cast<size_t>(width) * static_cast<size_t>(height) * 2);
  for (size_t i = 0; i + 3 < data.size(); i += 4) {
    data[i] = color.y;
    data[i + 1] = color.u;
    data[i + 2] = color.y;
    data[i + 3] = color.v;
  }
  return data;
}

/// A small valid JPEG (a grey 32 × 24 image with a white diagonal), made with OpenCV.
inline std::vector<uint8_t> SmallJpeg() {
  cv::Mat image(24, 32, CV_8UC3, cv::Scalar(90, 90, 90));
  cv::line(image, {0, 0}, {31, 23}, cv::Scalar(255, 255, 255), 2);
  std::vector<uint8_t> bytes;
  cv::imencode(".jpg", image, bytes);
  return bytes;
}

inline void WriteLineRun(const std::string& path, const LineRunSpec& spec = {}) {
  TestLogWriter log(path);
  if (!spec.run_info_config.empty()) {
    omniform_msgs::run_info_t info{};
    info.scenario = "pushed_box";
    info.config_path = "configs/pushed_box.yaml";
    info.config_text = spec.run_info_config;
    info.duration_s = spec.duration;
    info.time_mode = "lockstep";
    info.lcm_url = "memq://";
    log.Add(messages::kSimRunInfoChannel, info);
  }
  std::mt19937 random(7);
  const int ticks = static_cast<int>(std::lround(spec.duration / kTick));
  for (int k = 0; k < ticks; ++k) {
    const double t = k * kTick;
    const int64_t utime = static_cast<int64_t>(k) * 50'000;
    for (int robot = 1; robot <= spec.robots; ++robot) {
      omniform_msgs::pose_truth_t truth{};
      truth.utime = utime;
      truth.robot = robot;
      truth.tick = k;
      truth.x = spec.speed * t - 0.6 * (robot - 1);
      truth.v = spec.speed;
      truth.frame_corruption = omniform_msgs::pose_truth_t::FRAME_CLEAN;
      log.Add(messages::RobotChannel(robot, messages::kPoseTruth), truth);
      const LineFrames kind = spec.frames[static_cast<size_t>(robot - 1)];
      if (kind == LineFrames::kNone || t >= spec.frames_until - 1e-9) continue;
      omniform_msgs::frame_t frame{};
      frame.utime = utime;
      frame.robot = robot;
      frame.tick = k;
      frame.width = spec.frame_width;
      frame.height = spec.frame_height;
      if (kind == LineFrames::kYuyv || kind == LineFrames::kWrongSizeYuyv) {
        frame.format = omniform_msgs::frame_t::FORMAT_YUYV;
        frame.data = UniformYuyv(spec.frame_width, spec.frame_height, spec.colors[static_cast<size_t>(robot - 1)]);
        if (kind == LineFrames::kWrongSizeYuyv) frame.data.resize(frame.data.size() - 6);
      } else {
        frame.format = omniform_msgs::frame_t::FORMAT_JPEG;
        frame.data = SmallJpeg();
        if (kind == LineFrames::kTruncatedJpeg) {
          frame.data.resize(frame.data.size() / 2);
        } else {  // the JPEG start marker, then noise
          frame.data.assign(400, 0);
          for (auto& byte : frame.data) byte = static_cast<uint8_t>(random() & 0xff);
          frame.data[0] = 0xff, frame.data[1] = 0xd8;
        }
      }
      frame.size = static_cast<int32_t>(frame.data.size());
      log.Add(messages::RobotChannel(robot, messages::kImage), frame);
    }
    if (spec.box) {
      omniform_msgs::object_truth_t box{};
      box.utime = utime;
      box.tick = k;
      box.object = 0;
      box.x = spec.box_x + spec.speed * std::max(0.0, t - 2.0);
      box.y = spec.box_swerve * std::sin(kPi * t / spec.duration);
      box.speed = t >= 2.0 ? spec.speed : 0.0;
      box.in_contact = t >= 2.0 - 1e-9 && t < 16.0 - 1e-9 && !(t >= 8.0 - 1e-9 && t < 9.0 - 1e-9);
      log.Add(messages::kSimObjectTruthChannel, box);
    }
  }
  log.Close();
}

/// The scenario of a one-robot LineRun: R1 at the origin, a line of
/// speed · duration, the box at (box_x, box_y), report.settle_s 5.
inline std::string LineRunConfigYaml(const std::string& name, double box_x = 1.0, double box_y = 0.0,
                                     const std::string& leader_mode = "path") {
  std::string yaml = "%YAML:1.0\n---\nname: " + name +
                     "\nrobots:\n  - {id: 1, color: red, start: {x_m: 0.0, y_m: 0.0, theta_deg: 0}}\n";
  if (leader_mode == "path") {
    yaml += "leader:\n  segments:\n    - {type: line, length_m: 4.0, speed_mps: 0.2}\n";
  } else {
    yaml += "leader:\n  mode: explorer\n";
  }
  yaml += "objects:\n  - {x_m: " + std::to_string(box_x) + ", y_m: " + std::to_string(box_y) +
          "}\nreport:\n  settle_s: 5\n";
  return yaml;
}

/// A fresh path under /tmp for one test's files.
/// SIM.OBJECT_TRUTH of object 0 at tick k (utime in µs) touched by `robots`.
inline omniform_msgs::object_truth_t ObjectTouchedBy(int k, int64_t utime, const std::vector<int>& robots) {
  omniform_msgs::object_truth_t object{};
  object.utime = utime;
  object.tick = k;
  object.object = 0;
  object.contact_robots.assign(robots.begin(), robots.end());
  object.num_contacts = static_cast<int32_t>(robots.size());
  object.in_contact = !robots.empty();
  return object;
}

inline std::string TempPath(const std::string& name) {
  return "/tmp/omniform_report_" + std::to_string(::getpid()) + "_" + name;
}

}  // namespace omniform::testing
