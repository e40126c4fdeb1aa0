#pragma once
// The world of a run: static obstacles, movable objects, sensing noise, faults.
// Units: metres, seconds, radians, kilograms (the YAML spells the unit in
// each key; angles there are in degrees). Keys: configs/README.md.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "omniform/config/config_node.h"

namespace omniform::config {

enum class ObstacleType { kBox, kPolygon, kDisc, kWall };

/// A static obstacle. Box: centre, theta, length (along theta) × width.
/// Polygon: convex, 3..8 vertices (Box2D's limit), stored counter-clockwise.
/// Disc: centre, radius. Wall: segment from → to, of a thickness.
struct ObstacleConfig {
  ObstacleType type = ObstacleType::kBox;
  double x = 0.0, y = 0.0, theta = 0.0;  ///< [m, m, rad] box, disc
  double length = 0.0, width = 0.0;      ///< [m] box
  double radius = 0.0;                   ///< [m] disc
  std::vector<std::array<double, 2>> vertices;  ///< [m] polygon
  std::array<double, 2> from{}, to{};           ///< [m] wall
  double thickness = 0.05;                      ///< [m] wall
  double height = 0.3;                          ///< [m] drawn by the renderer
};

/// A movable box pushed by the team (distributed manipulation, §VI-B.4).
struct ObjectConfig {
  double x = 0.0, y = 0.0, theta = 0.0;  ///< [m, m, rad]
  double length = 0.4, width = 0.4;      ///< [m]
  double height = 0.3;                   ///< [m]
  double mass = 1.0;                     ///< [kg]
  double friction = 0.5;                 ///< ground friction coefficient μ
  /// The team carries it (the grasped box of §VI-B.4): each robot knows it
  /// is there, where it was at the start in the robot's own frame (the
  /// grasp that the formation's shape keeps, Remark 4), so its obstacle
  /// detector does not take it for an obstacle, and touching it is no
  /// collision in the run's verdict. A movable object that is not carried
  /// is an obstacle to the robots, and touching it is a collision.
  bool carried = false;
  /// [m] the grasp region: the object's footprint at the start, in each
  /// robot's start frame, grown by this on every side (what the object may
  /// shift or turn against the trucks while carried).
  double grasp_margin = 0.10;
  /// [N] the grasp's internal force (controllers/grasp_pressure.h): each
  /// truck that holds the carried object presses it by this much more than
  /// the formation's laws do, R1 holding back on it and the trucks behind it
  /// pushing, so that the object stays pressed against every truck; 0 (the
  /// default) leaves the grasp to the shape alone. Only with `carried`.
  double squeeze = 0.0;
};

/// How the robots sense: frames rendered and perceived by the vision
/// pipeline, or detections and obstacle readings computed from the truth
/// with the rendered pipeline's measured noise (large teams).
enum class SensingMode { kRendered, kGeometric };

/// The geometric sensor's model of what the rendered pipeline delivers
/// (DESIGN.md "Geometric sensing"). The defaults are tools/
/// formation_sensing_fit's fit to rendered runs with the paper's camera and
/// collars: configs/sensing_fit.yaml (seed 1; teammates from 0.5 to 4.1 m)
/// for the teammates, paper_switching (seed 3) for the obstacle distance. A
/// scenario with another camera or collar refits them.
struct GeometricSensingParams {
  double max_range = 4.1;               ///< [m] farthest teammate detected
  double min_range = 0.30;              ///< [m] nearest (the collar model's span)
  /// σ_β(ρ) = bearing_sigma[0] + bearing_sigma[1] ρ  [rad, rad/m]
  /// (fit: 0.035° + 0.011°/m)
  std::array<double, 2> bearing_sigma{6.1e-4, 1.9e-4};
  /// σ_ρ(ρ) = range_sigma[0] + range_sigma[1] ρ²  [m, 1/m] (fit: 0 + 0.0041 ρ²)
  std::array<double, 2> range_sigma{0.0, 0.0041};
  /// Chance that a teammate in view in an accepted frame is detected.
  double detection_probability = 0.99;
  double obstacle_range = 2.5;     ///< [m] farthest obstacle point reported (the detector's max_range)
  double obstacle_sigma = 0.0084;  ///< [m] σ of the nearest obstacle point's distance
};

/// What the renderer does to frames.
struct SensingParams {
  SensingMode mode = SensingMode::kRendered;
  double pixel_noise = 2.0;            ///< std of additive noise [grey levels of 255]
  double brightness_variation = 0.05;  ///< frame-to-frame brightness change, fraction
  /// Fraction of corrupted frames (paper: 15–20 %); in geometric mode the
  /// fraction of frames lost (detections_t.frame_rejected, no obstacle
  /// reading), as the rendered pipeline rejects every corrupted frame.
  double corruption_fraction = 0.175;
  GeometricSensingParams geometric;
};

enum class FaultType {
  kRestrain,  ///< hold the truck in place (paper Fig. 17: 5 s at t ≈ 65 s)
  kDrop,      ///< drop each of the robot's messages with `probability`
  kDelay,     ///< delay the robot's messages by `delay`
  kKillLink,  ///< lose all of the robot's traffic
};

/// A fault on robot `robot` during [start, end).
struct FaultConfig {
  FaultType type = FaultType::kRestrain;
  int robot = 0;
  double start = 0.0;        ///< [s]
  double end = 0.0;          ///< [s] > start
  double probability = 1.0;  ///< kDrop
  double delay = 0.0;        ///< [s] kDelay
};

ObstacleConfig ReadObstacleConfig(const ConfigNode& node);  ///< one entry of `obstacles`
ObjectConfig ReadObjectConfig(const ConfigNode& node);      ///< one entry of `objects`
SensingParams ReadSensingParams(const ConfigNode& node);    ///< the `sensing` map
FaultConfig ReadFaultConfig(const ConfigNode& node);        ///< one entry of `faults`
const EnumNames<ObstacleType>& ObstacleTypeNames();  ///< box, polygon, disc, wall
const EnumNames<FaultType>& FaultTypeNames();        ///< restrain, drop, delay, kill_link
const EnumNames<SensingMode>& SensingModeNames();    ///< rendered, geometric
std::string ToString(ObstacleType type);
std::string ToString(FaultType type);

}  // namespace omniform::config
