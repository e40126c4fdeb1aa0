#pragma once
// Passing an obstacle beside the path (docs/DESIGN.md "Passing posts"):
// the sideways offset of a follower's desired place that keeps P's track
// `clearance` from the nearest obstacle point ahead.
//
// SD_oC (eqs. 12-13) regulates the distance δ from P to the obstacle. A
// car-like truck moves P sideways only at d κ_max |v|, so when it enters
// SD_oC or meets the safety filter's barrier with the obstacle already
// abeam (δ < δ_safe, the obstacle within about 80° of the heading), it has
// no room left to turn out and stops. A formation that has drifted a few
// centimetres towards a post on its lane meets exactly that. This offset
// acts earlier: while the nearest obstacle point lies ahead of P (up to
// `lookahead`) or beside it (up to `behind` behind it) and less than
// `clearance` across the track the formation's place gives P, the desired
// place (in the leader's frame, which is the shape's frame at the
// formation's equilibrium) moves sideways, away from the point, by what
// is missing; after the obstacle is passed it moves back. The offset moves
// at `max_rate` at most, so that the laws of eqs. 2-3 and 20-21 take it as
// a slowly moving reference, and a reading lost for less than `hold`
// (a corrupt frame) keeps it.
//
// The track is the formation's own, not the robot's: the point's offset
// across it is the one measured from P plus the offset already applied,
// so the offset settles where P's track clears the point by `clearance`
// instead of swinging back as P moves out.
//
// Units: metres, seconds; points relative to P on the formation's axes (x
// forward, y left; FollowerControl takes the leader's frame, the shape's at
// equilibrium, so that a robot turning out does not turn the track with it).

#include <limits>

namespace omniform::formation {

struct PassClearanceParams {
  double clearance = 0.0;  ///< [m] >= 0: P's track to an obstacle point ahead; 0: off
  double lookahead = 1.5;  ///< [m] > 0: how far ahead of P a point is looked at
  double behind = 0.3;     ///< [m] >= 0: how far behind P a point is still being passed
  double max_rate = 0.1;   ///< [m/s] > 0: how fast the offset moves
  double hold = 1.0;       ///< [s] >= 0: a reading lost for less keeps the offset's target
};

/// Throws std::invalid_argument naming the field unless every parameter is in range.
void ValidatePassClearanceParams(const PassClearanceParams& params);

class PassClearance {
 public:
  explicit PassClearance(const PassClearanceParams& params);

  /// The offset [m, + left] of the desired place at `time_s`, given the
  /// nearest obstacle point (x, y) relative to P on the formation's axes, or
  /// `valid` false when none was seen. Non-finite coordinates count as no
  /// reading. Always 0 when the clearance is 0.
  double Update(double time_s, bool valid, double x, double y);

  double offset() const { return offset_; }

 private:
  PassClearanceParams params_;
  double offset_ = 0.0;
  double target_ = 0.0;
  double last_time_ = std::numeric_limits<double>::quiet_NaN();
  double last_seen_ = -std::numeric_limits<double>::infinity();
};

}  // namespace omniform::formation
