#pragma once
// ObstacleMemory: the obstacle detector's blind band bridged with the
// robot's own motion (§V's obstacle and collision detectors over time).
//
// Why. The camera sees the floor only from ObstacleDetector's first visible
// range on: past the chassis' top edge, 1.6 times the footprint's range
// with the default truck and camera — 0.40 m ahead, up to 0.47 m towards
// the footprint's corners. An obstacle whose base stands in the band between
// the footprint and that range hides the first floor sample of its rays, and
// one frame cannot tell where in the band it is: the detector puts it on the
// footprint's boundary and flags a collision, the safe reading of a single
// frame. But SD_oC holds δ_o = 0.5 m from the robot's centre (eqs. 12–13),
// at that band's outer edge, so a box passed at δ_o drifts in and out of the
// band, and single frames call it a collision: CollisionRecovery throws the
// robot out of its detour with nothing touched.
//
// What. The floor points where obstacle bases were seen (not hidden) are
// kept in the body frame and moved with the robot's own motion between
// frames (obstacles are static; the motion is the truck's executed arcs from
// its commands, estimators::FollowerMotionModel). A ray whose base is hidden
// is explained when a kept point in the band lies within explain_angle of
// it; the reading then takes the kept points as seen ones: δ, direction,
// and the collision rule (a point within collision_margin of the footprint).
// A hidden base nothing explains stays the detector's reading: a collision
// on the footprint's boundary (something appeared already inside the band,
// or the memory ran out).
// A kept point is dropped when it leaves the band (the camera sees that
// floor again, and the frame's own contacts replace it), when no hidden ray
// lies within explain_angle of it (its rays' first floor samples are seen:
// nothing tall stands there), and after max_travel of path or max_turn of
// heading since it was seen (dead reckoning's error grows with the motion).
// max_travel = 1 m covers a box's side seen from 0.4 m ahead until it is
// behind (0.4 + 0.5 m for the paper's box); it assumes the commands-to-motion
// model errs by ≲ 2.5 % of the path, so that a kept point is off by at most
// half the default collision margin. In the simulator the model is the
// truck's own drive (0.3 mm over 2.4 m in obstacle_memory_test); a real
// truck's slip is calibrated by the bridge's drive calibration. A truck held
// against the obstacle is still moved forwards by the model, so the kept
// points reach the footprint and the collision rule fires, as it must.
//
// Units: metres, radians; body frame as ObstacleDetector's.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "omniform/vision/obstacle_detector.h"

namespace omniform::vision {

struct ObstacleMemoryParams {
  double explain_angle = 0.175;  ///< [rad] (10°) a kept point explains hidden rays this close in azimuth (> 0)
  double band_tolerance = 0.05;  ///< [m] past the first visible range still counted in the band (>= 0)
  double max_travel = 1.0;       ///< [m] path driven since a point was seen (> 0)
  double max_turn = 0.785;       ///< [rad] (45°) heading turned since a point was seen (> 0)
};

class ObstacleMemory {
 public:
  /// Throws std::invalid_argument naming a parameter out of its range.
  explicit ObstacleMemory(const ObstacleMemoryParams& params = {});

  /// The reading of `detector`'s last Detect (`frame`, its result) with its
  /// hidden bases explained by the kept points, after moving them by
  /// `motion`: the robot's pose now in its body frame at the previous call,
  /// (x, y, θ) [m, m, rad]. Then keeps this frame's seen contacts.
  ObstacleReading Update(const ObstacleDetector& detector, const ObstacleReading& frame,
                         const Eigen::Vector3d& motion);

  void Reset() { points_.clear(); }
  std::size_t size() const { return points_.size(); }
  /// Hidden rays the last Update explained with kept points.
  int explained_rays() const { return explained_rays_; }

 private:
  struct Kept {
    Eigen::Vector2d point{0, 0};  // [m] body frame now
    double travel = 0.0;          // [m] path since seen
    double turn = 0.0;            // [rad] |heading change| since seen
  };
  ObstacleMemoryParams params_;
  std::vector<Kept> points_;
  std::vector<Kept> kept_;               // scratch
  std::vector<std::uint8_t> hidden_;     // per ray, scratch
  std::vector<std::uint8_t> explained_;  // per ray, scratch
  int explained_rays_ = 0;
};

}  // namespace omniform::vision
