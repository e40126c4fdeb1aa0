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
};

/// What the renderer does to frames.
struct SensingParams {
  double pixel_noise = 2.0;            ///< std of additive noise [grey levels of 255]
  double brightness_variation = 0.05;  ///< frame-to-frame brightness change, fraction
  double corruption_fraction = 0.175;  ///< fraction of corrupted frames (paper: 15–20 %)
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
std::string ToString(ObstacleType type);
std::string ToString(FaultType type);

}  // namespace omniform::config
