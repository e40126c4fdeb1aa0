#include "omniform/report/collision_counter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace omniform::report {

namespace {

using controllers::BodyPoint;

constexpr int kDiscSides = 32;
constexpr double kPi = 3.14159265358979323846;
// [m] overlaps thinner than this are touching, not colliding (float noise of
// a truck resting against a wall).
constexpr double kMinPenetration = 1e-6;

std::vector<BodyPoint> Rectangle(double cx, double cy, double theta, double length, double width) {
  const double c = std::cos(theta), s = std::sin(theta);
  const double hl = length / 2, hw = width / 2;
  std::vector<BodyPoint> corners;
  for (const auto& [bx, by] : {std::pair{hl, hw}, std::pair{-hl, hw}, std::pair{-hl, -hw}, std::pair{hl, -hw}}) {
    corners.push_back({cx + c * bx - s * by, cy + s * bx + c * by});
  }
  return corners;
}

// True when an edge normal of `a` separates a from b by more than `gap`.
bool HasSeparatingAxis(const std::vector<BodyPoint>& a, const std::vector<BodyPoint>& b, double gap) {
  for (size_t i = 0; i < a.size(); ++i) {
    const BodyPoint& p = a[i];
    const BodyPoint& q = a[(i + 1) % a.size()];
    const double nx = q.y - p.y, ny = p.x - q.x;
    const double norm = std::hypot(nx, ny);
    if (norm <= 0) continue;
    double min_a = std::numeric_limits<double>::infinity(), max_a = -min_a;
    double min_b = min_a, max_b = -min_a;
    for (const BodyPoint& v : a) {
      const double x = (v.x * nx + v.y * ny) / norm;
      min_a = std::min(min_a, x);
      max_a = std::max(max_a, x);
    }
    for (const BodyPoint& v : b) {
      const double x = (v.x * nx + v.y * ny) / norm;
      min_b = std::min(min_b, x);
      max_b = std::max(max_b, x);
    }
    const double threshold = gap > 0.0 ? -gap : kMinPenetration;
    if (max_a - min_b < threshold || max_b - min_a < threshold) return true;
  }
  return false;
}

// Counts an onset when `now` is true and the pair was not touching.
void Track(bool now, bool* touching, int* count) {
  if (now && !*touching) ++*count;
  *touching = now;
}

}  // namespace

bool ConvexPolygonsOverlap(const std::vector<BodyPoint>& a, const std::vector<BodyPoint>& b, double gap) {
  if (a.size() < 3 || b.size() < 3) return false;
  return !HasSeparatingAxis(a, b, gap) && !HasSeparatingAxis(b, a, gap);
}

CollisionCounter::CollisionCounter(std::map<int, Footprint> footprints,
                                   const std::vector<config::ObstacleConfig>& obstacles)
    : footprints_(std::move(footprints)) {
  for (const auto& obstacle : obstacles) obstacles_.push_back(ObstaclePolygon(obstacle));
}

std::vector<BodyPoint> CollisionCounter::Corners(int robot, const controllers::Pose& pose) const {
  const auto it = footprints_.find(robot);
  const Footprint footprint = it == footprints_.end() ? Footprint{} : it->second;
  return Rectangle(pose.x, pose.y, pose.theta, footprint.length, footprint.width);
}

std::vector<BodyPoint> CollisionCounter::ObstaclePolygon(const config::ObstacleConfig& obstacle) {
  switch (obstacle.type) {
    case config::ObstacleType::kBox:
      return Rectangle(obstacle.x, obstacle.y, obstacle.theta, obstacle.length, obstacle.width);
    case config::ObstacleType::kDisc: {
      std::vector<BodyPoint> polygon;
      for (int k = 0; k < kDiscSides; ++k) {
        const double angle = 2 * kPi * k / kDiscSides;
        polygon.push_back({obstacle.x + obstacle.radius * std::cos(angle), obstacle.y + obstacle.radius * std::sin(angle)});
      }
      return polygon;
    }
    case config::ObstacleType::kPolygon: {
      std::vector<BodyPoint> polygon;
      for (const auto& v : obstacle.vertices) polygon.push_back({v[0], v[1]});
      return polygon;
    }
    case config::ObstacleType::kWall: {
      const double dx = obstacle.to[0] - obstacle.from[0], dy = obstacle.to[1] - obstacle.from[1];
      return Rectangle((obstacle.from[0] + obstacle.to[0]) / 2, (obstacle.from[1] + obstacle.to[1]) / 2,
                       std::atan2(dy, dx), std::hypot(dx, dy), obstacle.thickness);
    }
  }
  return {};
}

void CollisionCounter::Observe(const std::map<int, controllers::Pose>& poses) {
  std::map<int, std::vector<BodyPoint>> bodies;
  for (const auto& [robot, pose] : poses) bodies[robot] = Corners(robot, pose);
  for (auto a = bodies.begin(); a != bodies.end(); ++a) {
    for (auto b = std::next(a); b != bodies.end(); ++b) {
      Track(ConvexPolygonsOverlap(a->second, b->second, kContactGap), &touching_robots_[{a->first, b->first}],
            &counts_.robot_robot);
    }
    for (size_t k = 0; k < obstacles_.size(); ++k) {
      Track(ConvexPolygonsOverlap(a->second, obstacles_[k], kContactGap), &touching_obstacle_[{a->first, static_cast<int>(k)}],
            &counts_.robot_obstacle);
    }
  }
}

}  // namespace omniform::report
