#include "omniform/vision/obstacle_memory.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace omniform::vision {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

ObstacleMemory::ObstacleMemory(const ObstacleMemoryParams& params) : params_(params) {
  const auto fail = [](const char* what) { throw std::invalid_argument(std::string("ObstacleMemory: ") + what); };
  if (!(params.explain_angle > 0.0 && params.explain_angle < kPi)) fail("explain_angle must be in (0, pi)");
  if (!(params.band_tolerance >= 0.0 && std::isfinite(params.band_tolerance))) fail("band_tolerance must be >= 0");
  if (!(params.max_travel > 0.0 && std::isfinite(params.max_travel))) fail("max_travel must be > 0");
  if (!(params.max_turn > 0.0 && std::isfinite(params.max_turn))) fail("max_turn must be > 0");
}

ObstacleReading ObstacleMemory::Update(const ObstacleDetector& detector, const ObstacleReading& frame,
                                       const Eigen::Vector3d& motion) {
  const int n = detector.NumRays();
  const double ray_step = 2.0 * kPi / n;
  const int reach = static_cast<int>(std::ceil(params_.explain_angle / ray_step));
  const auto ray_of = [&](const Eigen::Vector2d& p) {
    const double azimuth = std::atan2(p.y(), p.x());
    const int r = static_cast<int>(std::lround(azimuth / ray_step));
    return ((r % n) + n) % n;
  };
  const auto wrap = [n](int r) { return ((r % n) + n) % n; };

  // Move the kept points into the body frame now.
  const double c = std::cos(motion.z()), s = std::sin(motion.z());
  const double moved = std::hypot(motion.x(), motion.y()), turned = std::abs(motion.z());
  for (Kept& k : points_) {
    const Eigen::Vector2d q = k.point - motion.head<2>();
    k.point = {c * q.x() + s * q.y(), -s * q.x() + c * q.y()};
    k.travel += moved;
    k.turn += turned;
  }

  hidden_.assign(static_cast<std::size_t>(n), 0);
  bool any_hidden = false;
  for (int r = 0; r < n; ++r) {
    const auto contact = detector.ContactOf(r);
    if (contact && contact->hidden) hidden_[static_cast<std::size_t>(r)] = any_hidden = 1;
  }
  const auto hidden_near = [&](int r) {
    for (int k = -reach; k <= reach; ++k) {
      if (hidden_[static_cast<std::size_t>(wrap(r + k))]) return true;
    }
    return false;
  };

  // Keep the points still in the band next to a hidden ray; they explain
  // the hidden rays round them.
  kept_.clear();
  explained_.assign(static_cast<std::size_t>(n), 0);
  if (any_hidden) {
    for (const Kept& k : points_) {
      if (k.travel > params_.max_travel || k.turn > params_.max_turn) continue;
      const int r = ray_of(k.point);
      if (k.point.norm() > detector.FirstVisibleRange(r) + params_.band_tolerance) continue;
      if (!hidden_near(r)) continue;
      kept_.push_back(k);
      for (int j = -reach; j <= reach; ++j) explained_[static_cast<std::size_t>(wrap(r + j))] = 1;
    }
  }

  // The reading: the frame's seen contacts, the kept points, and the hidden
  // bases nothing explains (on the footprint's boundary: a collision).
  ObstacleReading reading = frame;
  explained_rays_ = 0;
  if (any_hidden) {
    const double margin = detector.Params().collision_margin;
    double nearest = std::numeric_limits<double>::infinity();
    double clearance = std::numeric_limits<double>::infinity();
    bool unexplained = false;
    const auto consider = [&](const Eigen::Vector2d& p) {
      clearance = std::min(clearance, detector.FootprintClearance(p));
      const double range = p.norm();
      if (range < nearest) {
        nearest = range;
        reading.nearest = p;
      }
    };
    for (int r = 0; r < n; ++r) {
      const auto contact = detector.ContactOf(r);
      if (!contact) continue;
      if (!contact->hidden) {
        consider(contact->point);
      } else if (explained_[static_cast<std::size_t>(r)]) {
        ++explained_rays_;
      } else {
        unexplained = true;
        consider(contact->point);
      }
    }
    for (const Kept& k : kept_) consider(k.point);
    reading.valid = std::isfinite(nearest);
    reading.distance = nearest;
    reading.direction = std::atan2(reading.nearest.y(), reading.nearest.x());
    reading.footprint_clearance = clearance;
    reading.collision = unexplained || clearance <= margin;
  }

  // Remember: the kept points and this frame's seen contacts.
  points_.swap(kept_);
  for (int r = 0; r < n; ++r) {
    const auto contact = detector.ContactOf(r);
    if (contact && !contact->hidden) points_.push_back(Kept{contact->point, 0.0, 0.0});
  }
  return reading;
}

}  // namespace omniform::vision
