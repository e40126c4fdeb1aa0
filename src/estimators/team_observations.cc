#include "omniform/estimators/team_observations.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace omniform::estimators {
namespace {

constexpr double kTinyDirection = 1e-12;

}  // namespace

TeamObservations::TeamObservations(int num_robots) : num_robots_(num_robots) {
  if (num_robots < 2 || num_robots > kMaxTeamSize) {
    throw std::invalid_argument("TeamObservations: num_robots = " + std::to_string(num_robots) +
                                ": expected 2.." + std::to_string(kMaxTeamSize));
  }
}

void TeamObservations::ThrowBadIndex(int observer, int target) const {
  throw std::out_of_range("TeamObservations: observation (" + std::to_string(observer) + ", " +
                          std::to_string(target) + "): expected two different indices in 0.." +
                          std::to_string(num_robots_ - 1));
}

void TeamObservations::SetDirection(int observer, int target, const Eigen::Vector3d& direction, double range,
                                    double range_sigma, double bearing_sigma) {
  DirectionObservation& entry = entries_[static_cast<size_t>(Index(observer, target))];
  entry.seen = true;
  entry.direction = direction;
  entry.range = range;
  entry.range_sigma = range_sigma;
  entry.bearing_sigma = bearing_sigma;
}

void TeamObservations::SetBearing(int observer, int target, double bearing, double range, double range_sigma,
                                  double bearing_sigma) {
  SetDirection(observer, target, Eigen::Vector3d(std::cos(bearing), std::sin(bearing), 0.0), range, range_sigma,
               bearing_sigma);
}

void TeamObservations::Hide(int observer, int target) {
  entries_[static_cast<size_t>(Index(observer, target))] = DirectionObservation{};
}

bool TeamObservations::DirectionUsable(int observer, int target) const {
  Eigen::Vector3d unit;
  return UsableUnitDirection(observer, target, &unit);
}

bool TeamObservations::RangeUsable(int observer, int target) const {
  return DirectionUsable(observer, target) && at(observer, target).HasUsableRange();
}

Eigen::Vector3d TeamObservations::UnitDirection(int observer, int target) const {
  return at(observer, target).direction.normalized();
}

bool TeamObservations::UsableUnitDirection(int observer, int target, Eigen::Vector3d* unit) const {
  const DirectionObservation& entry = at(observer, target);
  if (!entry.seen) return false;
  const double norm = entry.direction.norm();  // NaN or ∞ for a non-finite direction
  if (!std::isfinite(norm) || !(norm > kTinyDirection)) return false;
  *unit = entry.direction / norm;
  return true;
}

int TeamObservations::CountInvalid() const {
  int invalid = 0;
  for (int a = 0; a < num_robots_; ++a) {
    for (int b = 0; b < num_robots_; ++b) {
      if (a == b || !at(a, b).seen) continue;
      // A direction without a usable range is fine (ranges are optional), but
      // a range that is given must be valid.
      const DirectionObservation& entry = at(a, b);
      const bool range_given = entry.range != 0 || entry.range_sigma != 0;
      if (!DirectionUsable(a, b) || (range_given && !entry.HasUsableRange())) ++invalid;
    }
  }
  return invalid;
}

}  // namespace omniform::estimators
