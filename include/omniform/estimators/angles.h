#pragma once
// Angle helpers shared by the estimators. Radians throughout.

#include <cmath>

namespace omniform::estimators {

inline constexpr double kPi = 3.14159265358979323846;

/// Wraps an angle into (−π, π]. A non-finite input is returned unchanged (the
/// callers guard against it; wrapping must not hide a NaN).
inline double WrapAngle(double angle) {
  if (!std::isfinite(angle)) return angle;
  if (angle > -kPi && angle <= kPi) return angle;
  double wrapped = std::remainder(angle, 2.0 * kPi);  // in [−π, π]
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

}  // namespace omniform::estimators
