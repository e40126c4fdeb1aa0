#pragma once
// TeamObservations: what every robot of a team sees of every other one in one
// frame — the input of the centralized team localizer (§V-B). Entry (a, b) is
// robot a's observation of robot b: the direction vector û_ab in a's frame
// (Fig. 9) and, where the camera gives one, the range. An entry that is not
// seen is a line of sight that is occluded or out of range: together the
// `seen` flags are the paper's visibility matrix.
//
// Robots are indexed 0 … n−1; index 0 is R1, whose frame is the team frame.
// Units: metres, radians. Frames: each robot's body frame (x forward, y left,
// z up); planar bearings map to û = (cos β, sin β, 0).

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstddef>

namespace omniform::estimators {

/// The largest team (collar colours are at most 8, config/robot_config.h).
inline constexpr int kMaxTeamSize = 8;

struct DirectionObservation {
  bool seen = false;                                  ///< a detected b in this frame
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  ///< û_ab in a's frame; any length > 0
  double range = 0;          ///< m, a's range to b; ≤ 0 or non-finite: none
  double range_sigma = 0;    ///< m, > 0 for the range to be used
  double bearing_sigma = 0;  ///< rad, angular standard deviation of the direction (for σ figures only)

  /// A finite positive range with a finite positive sigma (the direction is not checked).
  bool HasUsableRange() const { return std::isfinite(range) && range > 0 && std::isfinite(range_sigma) && range_sigma > 0; }
};

class TeamObservations {
 public:
  /// Throws std::invalid_argument unless 2 ≤ num_robots ≤ kMaxTeamSize.
  explicit TeamObservations(int num_robots);

  int num_robots() const { return num_robots_; }
  /// Records a's observation of b. Throws std::out_of_range for a bad index or
  /// a == b. Values are not checked here: a zero, NaN or infinite direction or
  /// range is kept and reported by the localizer as an invalid observation.
  void SetDirection(int observer, int target, const Eigen::Vector3d& direction, double range, double range_sigma,
                    double bearing_sigma);
  /// Planar convenience: û = (cos bearing, sin bearing, 0) (detection_t fields).
  void SetBearing(int observer, int target, double bearing, double range, double range_sigma, double bearing_sigma);
  /// Marks a → b as not seen (occluded).
  void Hide(int observer, int target);
  const DirectionObservation& at(int observer, int target) const {
    return entries_[static_cast<size_t>(Index(observer, target))];
  }

  /// Seen with a non-zero direction of finite length (a NaN, ∞ or overflowing vector is not).
  bool DirectionUsable(int observer, int target) const;
  /// DirectionUsable and a finite positive range with a finite positive sigma.
  bool RangeUsable(int observer, int target) const;
  /// Unit û_ab; precondition DirectionUsable(a, b).
  Eigen::Vector3d UnitDirection(int observer, int target) const;
  /// DirectionUsable(a, b), and if so writes û_ab to *unit: one norm for both.
  bool UsableUnitDirection(int observer, int target, Eigen::Vector3d* unit) const;
  /// Entries that are seen but unusable (zero/NaN direction, bad range or sigma).
  int CountInvalid() const;

 private:
  // Inline: the localizer reads entries in its inner loops; the message is built out of line.
  int Index(int observer, int target) const {
    if (observer < 0 || observer >= num_robots_ || target < 0 || target >= num_robots_ || observer == target) {
      ThrowBadIndex(observer, target);
    }
    return observer * kMaxTeamSize + target;
  }
  [[noreturn]] void ThrowBadIndex(int observer, int target) const;
  int num_robots_;
  std::array<DirectionObservation, kMaxTeamSize * kMaxTeamSize> entries_{};
};

}  // namespace omniform::estimators
