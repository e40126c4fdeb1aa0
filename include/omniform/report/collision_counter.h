#pragma once
// Collisions of a run, counted from the simulator's truth: a collision is the
// onset of contact between two trucks' footprints (robot–robot) or between a
// truck's footprint and a static obstacle (robot–obstacle). A contact that
// lasts several ticks counts once; a pair that separates and touches again
// counts again.
//
// Contact, not overlap: Box2D keeps a skin of b2_polygonRadius (1 cm) round
// every polygon, so two bodies that touch in the simulator stand up to 2 cm
// apart and never overlap. A gap of kContactGap or less is contact.
//
// A truck is its chassis rectangle, length along its heading × width,
// centred on its pose (as in sim::SimWorld). Obstacles are the config's:
// boxes and polygons as given, discs as inscribed 32-gons (within 0.5 % of the
// radius), walls as rectangles of their thickness.
// Units: metres, radians, world frame. Pure: no I/O.
#include <map>
#include <vector>

#include "omniform/config/world_config.h"
#include "omniform/controllers/controller_types.h"

namespace omniform::report {

/// A truck's footprint [m].
struct Footprint {
  double length = 0.5;
  double width = 0.3;
};

struct CollisionCounts {
  int robot_robot = 0;
  int robot_obstacle = 0;
};

class CollisionCounter {
 public:
  /// `footprints`: by robot id; a robot not in it has the default Footprint.
  CollisionCounter(std::map<int, Footprint> footprints, const std::vector<config::ObstacleConfig>& obstacles);

  /// One instant of truth: every robot's pose at the same time, by id. Call
  /// in time order.
  void Observe(const std::map<int, controllers::Pose>& poses);

  const CollisionCounts& counts() const { return counts_; }

  /// The footprint's corners, counter-clockwise, world frame.
  std::vector<controllers::BodyPoint> Corners(int robot, const controllers::Pose& pose) const;

  /// The obstacle as a convex polygon, counter-clockwise, world frame.
  static std::vector<controllers::BodyPoint> ObstaclePolygon(const config::ObstacleConfig& obstacle);

 private:
  std::map<int, Footprint> footprints_;
  std::vector<std::vector<controllers::BodyPoint>> obstacles_;
  std::map<std::pair<int, int>, bool> touching_robots_;   // (a, b), a < b
  std::map<std::pair<int, int>, bool> touching_obstacle_;  // (robot, obstacle index)
  CollisionCounts counts_;
};

/// [m] the largest gap between two footprints (or a footprint and an
/// obstacle) that is contact: both bodies' Box2D skins (2 × 1 cm) and 5 mm.
inline constexpr double kContactGap = 0.025;

/// Whether two convex polygons (counter-clockwise or not) overlap with a
/// positive area — or, with `gap` > 0, come within `gap` of each other along
/// one of their edge normals (separating-axis test: at a corner facing a
/// corner the distance counted is up to √2 × gap; touching edges do not
/// count at gap 0).
bool ConvexPolygonsOverlap(const std::vector<controllers::BodyPoint>& a, const std::vector<controllers::BodyPoint>& b,
                           double gap = 0.0);

}  // namespace omniform::report
