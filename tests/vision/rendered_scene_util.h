#pragma once
// Scenes for the vision tests drawn by the simulator's renderer
// (sim::OmniRenderer), whose geometry is the truth: scenarios built in code,
// clean or noisy frames of one robot, and the truth the tests compare with.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "omniform/config/scenario_config.h"
#include "omniform/messages/messages.h"
#include "omniform/sim/omni_renderer.h"
#include "omniform/sim/sim_world.h"
#include "omniform/vision/image_view.h"

namespace omniform::vision::testing {

/// Robots with the default palette's colours in order (robot i wears colour
/// i − 1), at `poses` (world frame), and no obstacle yet.
inline config::ScenarioConfig Scenario(const std::vector<config::Pose2>& poses, int seed = 3) {
  config::ScenarioConfig scenario;
  scenario.name = "vision_test";
  scenario.run.seed = seed;
  scenario.run.physics_step = 0.002;
  scenario.colors = config::DefaultColors();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    config::RobotConfig robot;
    robot.id = static_cast<int>(i + 1);
    robot.color = scenario.colors[i].name;
    robot.start = poses[i];
    scenario.robots.push_back(robot);
  }
  return scenario;
}

inline config::ObstacleConfig Box(double x, double y, double theta, double length, double width, double height = 0.3) {
  config::ObstacleConfig box;
  box.type = config::ObstacleType::kBox;
  box.x = x;
  box.y = y;
  box.theta = theta;
  box.length = length;
  box.width = width;
  box.height = height;
  return box;
}

/// A point given in the world frame, in robot `pose`'s body frame.
inline Eigen::Vector2d ToBody(const config::Pose2& pose, const Eigen::Vector2d& world) {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const Eigen::Vector2d d = world - Eigen::Vector2d(pose.x, pose.y);
  return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
}

/// The point of a convex polygon (world frame) nearest to `point`, and the
/// corners of a box obstacle.
inline Eigen::Vector2d NearestOnSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return a + t * ab;
}
inline std::vector<Eigen::Vector2d> BoxCorners(const config::ObstacleConfig& box) {
  const double c = std::cos(box.theta), s = std::sin(box.theta);
  std::vector<Eigen::Vector2d> corners;
  for (const auto& [u, v] : {std::pair{0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}, {-0.5, -0.5}}) {
    const double x = u * box.length, y = v * box.width;
    corners.emplace_back(box.x + c * x - s * y, box.y + s * x + c * y);
  }
  return corners;
}
inline Eigen::Vector2d NearestOnPolygon(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& polygon) {
  Eigen::Vector2d best = polygon[0];
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const Eigen::Vector2d q = NearestOnSegment(p, polygon[i], polygon[(i + 1) % polygon.size()]);
    if ((q - p).norm() < (best - p).norm()) best = q;
  }
  return best;
}

/// A YUYV frame's view.
inline ImageView View(const omniform_msgs::frame_t& frame) {
  return {frame.data.data(), frame.data.size(), frame.width, frame.height, PixelFormat::kYuyv};
}

/// Frames judged and rejected, for the corrupt-frame bounds (raw and JPEG).
struct Tally {
  int frames = 0, rejected = 0;
  double rate() const { return frames > 0 ? static_cast<double>(rejected) / frames : 0.0; }
};

}  // namespace omniform::vision::testing
