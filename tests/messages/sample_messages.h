// Filled-in instances of every message type, for round-trip and fuzz tests.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "omniform/messages/lcm_schema.h"
#include "omniform/messages/messages.h"
#include "omniform_test/probe_outer_t.hpp"

namespace omniform::testing {

inline omniform_test::probe_outer_t SampleProbe() {
  omniform_test::probe_outer_t m;
  m.utime = 123456789;
  m.num_values = 3;
  m.values = {1, -2, INT64_MAX};
  m.label = "probe";
  m.num_inner = 2;
  m.inner.resize(2);
  m.inner[0].num_names = 2;
  m.inner[0].names = {"a", "bc"};
  m.inner[0].flags[0] = true;
  m.inner[0].flags[1] = false;
  m.inner[1].num_names = 0;
  m.inner[1].flags[0] = false;
  m.inner[1].flags[1] = true;
  m.rows = 2;
  m.cols = 3;
  m.grid = {{1, 2, 3}, {4, 5, 6}};
  for (int i = 0; i < 4; ++i) m.blob[i] = static_cast<uint8_t>(i);
  return m;
}

template <typename T> T Sample();

template <> inline omniform_msgs::frame_t Sample() {
  omniform_msgs::frame_t m{};
  m.utime = 50000; m.robot = 2; m.tick = 1; m.camera_id = 0;
  m.width = 4; m.height = 2; m.format = omniform_msgs::frame_t::FORMAT_YUYV;
  m.data.assign(16, 128); m.size = 16;
  return m;
}
template <> inline omniform_msgs::detections_t Sample() {
  omniform_msgs::detections_t m{};
  m.utime = 50000; m.robot = 2; m.tick = 1; m.frame_rejected = false;
  m.num_detections = 2;
  m.detections.resize(2);
  m.detections[0].teammate = 1; m.detections[0].bearing = 3.1; m.detections[0].range = 0.6;
  m.detections[1].teammate = 3; m.detections[1].bearing = -0.5; m.detections[1].range = 1.2;
  return m;
}
template <> inline omniform_msgs::obstacle_t Sample() {
  omniform_msgs::obstacle_t m{};
  m.utime = 1; m.robot = 1; m.valid = true; m.nearest_x = 0.4; m.distance = 0.4; m.collision = false;
  return m;
}
template <> inline omniform_msgs::leader_estimate_t Sample() {
  omniform_msgs::leader_estimate_t m{};
  m.utime = 1; m.robot = 2; m.leader = 1; m.status = omniform_msgs::leader_estimate_t::STATUS_TRACKING;
  m.rho = 0.6; m.beta = 3.14; m.state_size = 3; m.state = {0.1, 0.2, 0.3};
  m.covariance = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  return m;
}
template <> inline omniform_msgs::team_pose_t Sample() {
  omniform_msgs::team_pose_t m{};
  m.utime = 1; m.mode = omniform_msgs::team_pose_t::MODE_TRIANGULATION; m.scale = 1.0;
  m.num_robots = 3; m.poses.resize(3);
  for (int i = 0; i < 3; ++i) { m.poses[i].robot = i + 1; m.poses[i].valid = true; m.poses[i].x = i; }
  m.visible = {{false, true, true}, {true, false, true}, {true, true, false}};
  return m;
}
template <> inline omniform_msgs::formation_t Sample() {
  omniform_msgs::formation_t m{};
  m.utime = 1; m.seq = 4; m.shape = "triangle"; m.num_robots = 3;
  m.shape_x = {0, -0.6, -0.6}; m.shape_y = {0, 0.4, -0.4};
  m.num_edges = 2; m.edges.resize(2);
  m.edges[0].from_robot = 1; m.edges[0].to_robot = 2; m.edges[0].desired_l = 0.7;
  m.edges[1].from_robot = 1; m.edges[1].to_robot = 3; m.edges[1].desired_l = 0.7;
  m.scale = 1.0;
  return m;
}
template <> inline omniform_msgs::command_t Sample() {
  omniform_msgs::command_t m{};
  m.utime = 1; m.robot = 2; m.tick = 7; m.seq = 7; m.v = 0.3; m.omega = -0.1; m.saturated = true;
  return m;
}
template <> inline omniform_msgs::mode_t Sample() {
  omniform_msgs::mode_t m{};
  m.utime = 1; m.robot = 3; m.mode = "formation/SSC"; m.previous = "formation/SBC";
  m.guard = "both leaders within r1"; m.lyapunov_valid = true; m.lyapunov = 0.25;
  return m;
}
template <> inline omniform_msgs::pose_truth_t Sample() {
  omniform_msgs::pose_truth_t m{};
  m.utime = 1; m.robot = 1; m.x = 1; m.y = 2; m.theta = 0.5; m.v = 0.4;
  m.in_contact = true; m.frame_corruption = omniform_msgs::pose_truth_t::FRAME_SNOW;
  return m;
}
template <> inline omniform_msgs::object_truth_t Sample() {
  omniform_msgs::object_truth_t m{};
  m.utime = 5; m.tick = 1; m.object = 0; m.x = 2.5; m.y = -1; m.theta = 0.2; m.speed = 0.1; m.in_contact = true;
  return m;
}
template <> inline omniform_msgs::run_info_t Sample() {
  omniform_msgs::run_info_t m{};
  m.utime = 0; m.scenario = "paper_switching"; m.config_path = "configs/paper_switching.yaml";
  m.config_text = "%YAML:1.0\nname: x\n"; m.seed = 3; m.duration_s = 12; m.time_mode = "lockstep";
  m.lcm_url = "memq://"; m.inproc = true; m.frame_format = omniform_msgs::frame_t::FORMAT_YUYV;
  return m;
}
template <> inline omniform_msgs::sim_clock_t Sample() {
  omniform_msgs::sim_clock_t m{};
  m.utime = 1000; m.tick = 20; m.real_time_factor = 3.5; m.running = true;
  return m;
}
template <> inline omniform_msgs::heartbeat_t Sample() {
  omniform_msgs::heartbeat_t m{};
  m.utime = 1; m.robot = 2; m.seq = 9; m.process = "formation_node";
  m.state = omniform_msgs::heartbeat_t::STATE_RUNNING;
  return m;
}
template <> inline omniform_msgs::detection_t Sample() {
  omniform_msgs::detection_t m{};
  m.teammate = 1; m.bearing = 1.0; m.range = 0.5;
  return m;
}
template <> inline omniform_msgs::robot_pose_t Sample() {
  omniform_msgs::robot_pose_t m{};
  m.robot = 1; m.valid = true;
  return m;
}
template <> inline omniform_msgs::formation_edge_t Sample() {
  omniform_msgs::formation_edge_t m{};
  m.from_robot = 1; m.to_robot = 2; m.desired_l = 0.6;
  return m;
}
template <> inline omniform_test::probe_outer_t Sample() { return SampleProbe(); }

template <typename T>
std::vector<uint8_t> Encode(const T& message) {
  std::vector<uint8_t> bytes(static_cast<size_t>(message.getEncodedSize()));
  message.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

/// Writes LCM's big-endian wire format by hand, to build malicious buffers.
class WireWriter {
 public:
  WireWriter& I8(int8_t v) { return Put(static_cast<uint8_t>(v), 1); }
  WireWriter& I16(int16_t v) { return Put(static_cast<uint16_t>(v), 2); }
  WireWriter& I32(int32_t v) { return Put(static_cast<uint32_t>(v), 4); }
  WireWriter& I64(int64_t v) { return Put(static_cast<uint64_t>(v), 8); }
  WireWriter& String(const std::string& s) {
    I32(static_cast<int32_t>(s.size() + 1));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
    return *this;
  }
  WireWriter& Raw(std::vector<uint8_t> raw) {
    bytes_.insert(bytes_.end(), raw.begin(), raw.end());
    return *this;
  }
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  WireWriter& Put(uint64_t v, int width) {
    for (int b = width - 1; b >= 0; --b) bytes_.push_back(static_cast<uint8_t>(v >> (8 * b)));
    return *this;
  }
  std::vector<uint8_t> bytes_;
};

}  // namespace omniform::testing

const char* OmniformTestSchemaText();  // generated from tests/messages/*.lcm

namespace omniform::testing {
/// Adds the test-only probe types to the global registry (idempotent).
inline void RegisterProbeSchema() {
  messages::LcmSchemaRegistry::Global().AddSchemaText(OmniformTestSchemaText(), "tests/messages");
}
}  // namespace omniform::testing
