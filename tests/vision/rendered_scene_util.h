#pragma once
// Scenes for the vision tests drawn by the simulator's renderer
// (sim::OmniRenderer), whose geometry is the truth: scenarios built in code,
// clean or noisy frames of one robot, and the truth the tests compare with.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <map>
#include <random>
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
/// Robot 1's frame of `world` at `tick` with the scenario's pixel noise and
/// corruption off (corrupted frames are rejected before the obstacle
/// detector sees them).
inline omniform_msgs::frame_t NoisyFrame(config::ScenarioConfig scenario, const sim::SimWorld& world, int64_t tick) {
  scenario.sensing.corruption_fraction = 0.0;
  sim::OmniRenderer renderer(scenario);
  omniform_msgs::frame_t frame;
  renderer.Render(1, world, tick, &frame);
  return frame;
}

inline ImageView View(const omniform_msgs::frame_t& frame) {
  return {frame.data.data(), frame.data.size(), frame.width, frame.height, PixelFormat::kYuyv};
}

/// Frames judged and rejected, for the corrupt-frame bounds (raw and JPEG).
struct Tally {
  int frames = 0, rejected = 0;
  double rate() const { return frames > 0 ? static_cast<double>(rejected) / frames : 0.0; }
};

/// Rejections by what the link did to the frames.
struct RejectionTallies {
  Tally clean, corrupted;
  std::map<sim::Corruption, Tally> by_kind;
  void Add(sim::Corruption kind, bool rejected) {
    Tally& tally = kind == sim::Corruption::kNone ? clean : corrupted;
    ++tally.frames;
    tally.rejected += rejected;
    ++by_kind[kind].frames;
    by_kind[kind].rejected += rejected;
  }
  bool Enough(int frames) const { return clean.frames >= frames && corrupted.frames >= frames; }
};

/// Robot 1 near the origin and seven teammates round it, 0.6–2.0 m away at
/// roughly even bearings (±0.1 rad), headings random: one scene of the
/// collar-accuracy tests (raw and JPEG), drawn from `rng`.
inline std::vector<config::Pose2> RingOfSevenTeammates(std::mt19937& rng) {
  constexpr double kTwoPi = 6.28318530717958647692;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const config::Pose2 me{unit(rng) - 0.5, unit(rng) - 0.5, kTwoPi * unit(rng)};
  std::vector<config::Pose2> poses{me};
  const double offset = kTwoPi * unit(rng);
  for (int j = 0; j < 7; ++j) {
    const double bearing = offset + j * kTwoPi / 7 + 0.2 * (unit(rng) - 0.5);
    const double range = 0.6 + 1.4 * unit(rng);
    poses.push_back({me.x + range * std::cos(bearing), me.y + range * std::sin(bearing), kTwoPi * unit(rng)});
  }
  return poses;
}

/// The corrupt-frame scenes (raw and JPEG): three robots driving circles,
/// an obstacle in view, half the frames corrupted; every robot's frame of
/// every tick goes to `judge` (robot, frame, what the link did to it) until
/// `done()` says enough, at most `max_ticks` ticks. False if that was not
/// enough.
inline bool DriveCorruptFrameScenes(const std::function<void(int, const omniform_msgs::frame_t&, sim::Corruption)>& judge,
                                    const std::function<bool()>& done, int64_t max_ticks = 400) {
  config::ScenarioConfig scenario = Scenario({{0.0, 0.0, 0.0}, {1.2, 0.4, 1.0}, {-0.8, 1.1, -0.5}}, 11);
  scenario.sensing.corruption_fraction = 0.5;
  scenario.obstacles.push_back(Box(0.6, -1.4, 0.3, 0.5, 0.5));
  sim::SimWorld world(scenario);
  sim::OmniRenderer renderer(scenario);
  world.SetCommand(1, {0.5, 0.4});
  world.SetCommand(2, {0.4, -0.5});
  world.SetCommand(3, {0.6, 0.3});
  for (int64_t tick = 0; !done(); ++tick) {
    if (tick >= max_ticks) return false;
    world.Step(0.05);
    for (int robot = 1; robot <= 3; ++robot) {
      omniform_msgs::frame_t frame;
      const sim::Corruption kind = renderer.Render(robot, world, tick, &frame).corruption;
      judge(robot, frame, kind);
    }
  }
  return true;
}

}  // namespace omniform::vision::testing
