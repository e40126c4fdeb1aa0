#pragma once
// SafetyHold: tells when the safety filter's barrier has stopped a robot for
// good (docs/DESIGN.md "Safety filter"). A barrier certificate changes the
// command as little as it can; when the nominal command points into a
// constraint, the least change is to stand, and the filter alone never lets
// go: the law keeps asking, the barrier keeps refusing (a CBF deadlock). A
// car-like truck is held so more often than a point robot: it cannot turn in
// place, so a point binding ahead at an angle its curvature limit cannot
// steer away from leaves it no forward command at all (safety_filter.h, the
// two cones).
//
// A frame holds the robot when the filter intervened, the nominal speed (the
// law's command after the truck's limits, as the filter was given it) is at
// least min_speed and the filtered speed below speed_fraction of it. A
// hold that lasts hold_after seconds is a deadlock: Update names the bearing
// of the point that holds it (SafetyReport::binding_bearing), once, and
// starts counting again — a robot still held after the next hold_after is
// named again. The caller's hybrid controller answers with its collision
// recovery (collision_recovery.h: away from that bearing, the nose swung
// away from it), whose own commands still pass through the filter.
//
// hold_after of 3/γ (SafetyHoldParamsFor): the barrier lets the clearance h
// fall as e^{−γ t} at most (ḣ ≥ −γ h), so after three of its time constants
// a robot still held has nothing left of its approach: it stands.
//
// Units: seconds, metres per second, radians.

#include <cmath>

#include "omniform/safety/safety_filter.h"

namespace omniform::safety {

struct SafetyHoldParams {
  double hold_after = 3.0;      ///< [s] > 0
  double min_speed = 0.05;      ///< [m/s] > 0: a nominal slower than this is not held back
  double speed_fraction = 0.2;  ///< in (0, 1): filtered |v| below this share of the nominal |v|
};

/// Throws std::invalid_argument naming the field when a value is out of range.
void ValidateSafetyHoldParams(const SafetyHoldParams& params);

/// hold_after = 3 / γ of the filter (γ > 0), the other fields their defaults.
SafetyHoldParams SafetyHoldParamsFor(double gamma);

class SafetyHold {
 public:
  /// Throws std::invalid_argument on bad params.
  explicit SafetyHold(const SafetyHoldParams& params);

  /// One control period's filter report at `time_s` (non-decreasing). The
  /// binding point's bearing [rad, body frame] on the frame a hold reaches
  /// hold_after, else NaN. A non-finite time counts as no hold.
  double Update(double time_s, const SafetyReport& report);

  /// True while the current frames hold the robot (whatever their length).
  bool holding() const { return std::isfinite(held_from_); }

 private:
  SafetyHoldParams params_;
  double held_from_;  ///< [s] start of the current hold; NaN when not held
};

}  // namespace omniform::safety
