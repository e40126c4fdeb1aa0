#pragma once
// Geometric sensing (DESIGN.md "Geometric sensing"): what each robot's
// vision would deliver, computed from the simulator's truth instead of a
// rendered frame — for teams too large to render.
//
// Per robot and tick, the same messages the vision pipeline publishes:
// - R<i>.DETECTIONS: every teammate whose collar axis lies within
//   [min_range, max_range] of the robot's camera axis and is not hidden —
//   a static obstacle or a movable object crossing the line of sight hides
//   it (they stand taller than the line from the mirror to a collar), and
//   so does another robot's collar (a cylinder of its radius round its axis)
//   nearer on that line; a truck's chassis, lower than the line, does not.
//   Bearing and range carry Gaussian noise of the measured model
//   (config::GeometricSensingParams: σ_β = b0 + b1 ρ, σ_ρ = r0 + r2 ρ²), and
//   the message's sigmas are the model's, as the rendered detector reports
//   its own. A teammate in view is detected with detection_probability.
// - R<i>.OBSTACLE: the nearest point of a static obstacle or of a movable
//   object the robot does not carry to its camera axis within
//   obstacle_range (teammates are not obstacles here: the rendered detector
//   masks those it sees), its distance with obstacle_sigma of noise, and the
//   collision flag of the rendered detector's rule: an obstacle within
//   collision_margin of the truck's footprint. No occlusion is modelled for
//   obstacles: the nearest point of an obstacle faces the robot.
// - A frame lost with probability sensing.corruption_fraction (the rendered
//   pipeline rejects every corrupted frame): detections_t.frame_rejected and
//   no detection, and no obstacle reading — as the vision agents do.
//
// Every draw comes from a generator seeded by (run seed, robot, tick), so a
// robot's readings do not depend on the order robots are sensed in or on
// how many threads sense them. Thread-safe after Update(): Sense() only
// reads the snapshot.
//
// Frames: world poses in; body frame of the observer out (x forward, y
// left, origin on the camera axis, the truck's centre). Units: m, rad.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "omniform/config/scenario_config.h"
#include "omniform/controllers/controller_types.h"
#include "omniform/messages/messages.h"

namespace omniform::sim {

/// One tick's truth as the sensor needs it.
struct SensedWorld {
  std::vector<controllers::Pose> robots;   ///< robot r at index r − 1
  std::vector<controllers::Pose> objects;  ///< scenario.objects order
};

/// A convex region or a disc of the floor, world frame.
struct FloorShape {
  bool disc = false;
  std::vector<Eigen::Vector2d> vertices;  ///< convex polygon, counter-clockwise (when !disc)
  Eigen::Vector2d centre{0, 0};           ///< disc
  double radius = 0.0;                    ///< disc
  Eigen::Vector2d lo{0, 0}, hi{0, 0};     ///< bounding box
};

/// The shape of a static obstacle of the config (box, polygon, disc, wall).
FloorShape ShapeOfObstacle(const config::ObstacleConfig& obstacle);
/// A rectangle length × width centred on `pose`, long side along its heading.
FloorShape RectangleAt(const controllers::Pose& pose, double length, double width);
/// Whether the segment a–b meets `shape` (touching counts).
bool SegmentMeets(const FloorShape& shape, const Eigen::Vector2d& a, const Eigen::Vector2d& b);
/// The point of `shape` nearest to `p` (p itself when inside) and its distance.
double NearestPoint(const FloorShape& shape, const Eigen::Vector2d& p, Eigen::Vector2d* nearest);
/// Least distance between two shapes; 0 when they overlap.
double ShapeDistance(const FloorShape& a, const FloorShape& b);

class GeometricSensor {
 public:
  /// Throws std::invalid_argument when the scenario's geometric model is out
  /// of range (config validation has said so already for a loaded config).
  explicit GeometricSensor(const config::ScenarioConfig& scenario);

  /// Takes this tick's truth (one call per tick, before Sense()).
  void Update(const SensedWorld& world);

  /// Robot `robot`'s readings of tick `tick`. Returns false when its frame
  /// is lost: `*detections` is then the rejected frame's message and
  /// `*obstacle` is not to be published. `noise` false: the truth itself
  /// (every teammate in view detected, no loss) — what the fit compares with.
  bool Sense(int robot, int64_t tick, omniform_msgs::detections_t* detections, omniform_msgs::obstacle_t* obstacle,
             bool noise = true) const;

  const config::GeometricSensingParams& Params() const { return params_; }

 private:
  struct RobotInfo {
    int id = 0;
    int color = 0;
    double collar_radius = 0.0;
    double length = 0.0, width = 0.0;
  };
  void Neighbours(const Eigen::Vector2d& p, double radius, std::vector<int>* out) const;

  config::GeometricSensingParams params_;
  double frame_loss_ = 0.0;
  double collision_margin_ = 0.0;
  uint64_t seed_ = 0;
  std::vector<RobotInfo> robots_;
  std::vector<FloorShape> obstacles_;        // static
  std::vector<config::ObjectConfig> object_configs_;
  // The tick's snapshot.
  std::vector<controllers::Pose> poses_;
  std::vector<FloorShape> objects_;          // at this tick's poses
  // Robots binned in square cells of side cell_ (a uniform grid).
  double cell_ = 1.0;
  int64_t cell_x0_ = 0, cell_y0_ = 0, cells_x_ = 0, cells_y_ = 0;
  std::vector<std::vector<int>> grid_;
};

}  // namespace omniform::sim
