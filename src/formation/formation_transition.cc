#include "omniform/formation/formation_transition.h"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>

#include "omniform/controllers/controller_types.h"

namespace omniform::formation {

double QuinticStep(double tau, double* rate) {
  const double t = std::clamp(tau, 0.0, 1.0);
  if (rate != nullptr) *rate = 30.0 * t * t * (1.0 - t) * (1.0 - t);
  return t * t * t * (10.0 + t * (-15.0 + 6.0 * t));
}

SeparationBearing FromLeaderFrame(const SeparationBearing& place, double relative_heading) {
  return {place.separation, controllers::WrapAngle(place.bearing + 0.5 * relative_heading)};
}

SeparationBearing ToLeaderFrame(const SeparationBearing& place, double relative_heading) {
  return {place.separation, controllers::WrapAngle(place.bearing - 0.5 * relative_heading)};
}

TransitionReference PolarRamp(const SeparationBearing& from, const SeparationBearing& to, double elapsed,
                              double speed) {
  // l and ψ linear in one parameter (ψ the short way round), which moves at
  // `speed` along the path's length.
  const double dl = to.separation - from.separation;
  const double dpsi = controllers::WrapAngle(to.bearing - from.bearing);
  const double length = std::hypot(dl, 0.5 * (from.separation + to.separation) * dpsi);
  const double s = length > 0.0 ? std::clamp(elapsed * speed / length, 0.0, 1.0) : 1.0;
  if (s >= 1.0) return {to, 0.0, 0.0, true};
  return {{from.separation + s * dl, controllers::WrapAngle(from.bearing + s * dpsi)}, 0.0, 0.0, false};
}

TransitionReference SmoothPlaceTransition(const SeparationBearing& from, const SeparationBearing& to,
                                          double elapsed, double duration) {
  if (!(duration > 0.0) || !(elapsed < duration)) return {to, 0.0, 0.0, true};
  double ds_dtau = 0.0;
  const double s = QuinticStep(elapsed / duration, &ds_dtau);
  const double s_rate = ds_dtau / duration;
  const Eigen::Vector2d start = from.separation * Eigen::Vector2d(std::cos(from.bearing), std::sin(from.bearing));
  const Eigen::Vector2d end = to.separation * Eigen::Vector2d(std::cos(to.bearing), std::sin(to.bearing));
  const Eigen::Vector2d step = end - start;
  // The segment's point nearest R_i's centre.
  const double along = step.squaredNorm() > 0.0 ? std::clamp(-start.dot(step) / step.squaredNorm(), 0.0, 1.0) : 0.0;
  const double nearest = (start + along * step).norm();
  if (nearest < kMinSegmentFraction * std::min(from.separation, to.separation)) {
    // Through (or by) the leader: round it instead, on the same profile.
    const double dl = to.separation - from.separation;
    const double dpsi = controllers::WrapAngle(to.bearing - from.bearing);
    return {{from.separation + s * dl, controllers::WrapAngle(from.bearing + s * dpsi)}, s_rate * dl, s_rate * dpsi,
            false};
  }
  const Eigen::Vector2d place = start + s * step;
  const Eigen::Vector2d velocity = s_rate * step;
  const double l = place.norm();
  // l̇ = p·ṗ / l,  ψ̇ = (p × ṗ) / l².
  return {{l, controllers::WrapAngle(std::atan2(place.y(), place.x()))},
          place.dot(velocity) / l,
          (place.x() * velocity.y() - place.y() * velocity.x()) / (l * l),
          false};
}

}  // namespace omniform::formation
