#include "omniform/sim/geometric_sensor.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "omniform/vision/obstacle_detector.h"

namespace omniform::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

void Bound(FloorShape* shape) {
  if (shape->disc) {
    shape->lo = shape->centre.array() - shape->radius;
    shape->hi = shape->centre.array() + shape->radius;
    return;
  }
  shape->lo = shape->hi = shape->vertices.front();
  for (const Eigen::Vector2d& v : shape->vertices) {
    shape->lo = shape->lo.cwiseMin(v);
    shape->hi = shape->hi.cwiseMax(v);
  }
}

FloorShape Polygon(std::vector<Eigen::Vector2d> vertices) {
  // Counter-clockwise, whatever order the config gave.
  double twice_area = 0.0;
  for (size_t k = 0; k < vertices.size(); ++k) twice_area += Cross(vertices[k], vertices[(k + 1) % vertices.size()]);
  if (twice_area < 0.0) std::reverse(vertices.begin(), vertices.end());
  FloorShape shape;
  shape.vertices = std::move(vertices);
  Bound(&shape);
  return shape;
}

FloorShape Rectangle(const Eigen::Vector2d& centre, double theta, double length, double width) {
  const Eigen::Vector2d along(std::cos(theta) * length / 2, std::sin(theta) * length / 2);
  const Eigen::Vector2d across(-std::sin(theta) * width / 2, std::cos(theta) * width / 2);
  return Polygon({centre - along - across, centre + along - across, centre + along + across, centre - along + across});
}

double PointSegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                            Eigen::Vector2d* nearest) {
  const Eigen::Vector2d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  *nearest = a + t * ab;
  return (p - *nearest).norm();
}

bool BoxesOverlap(const Eigen::Vector2d& lo1, const Eigen::Vector2d& hi1, const Eigen::Vector2d& lo2,
                  const Eigen::Vector2d& hi2) {
  return lo1.x() <= hi2.x() && lo2.x() <= hi1.x() && lo1.y() <= hi2.y() && lo2.y() <= hi1.y();
}

// Counter-based draws: splitmix64 over (seed, robot, tick, stream), so a
// robot's noise of a tick is the same whoever senses it, in any order.
class Draws {
 public:
  using result_type = uint64_t;
  Draws(uint64_t seed, int robot, int64_t tick)
      : state_(seed ^ (static_cast<uint64_t>(robot) * 0x9E3779B97F4A7C15ull) ^
               (static_cast<uint64_t>(tick) * 0xD1B54A32D192ED03ull)) {}
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return std::numeric_limits<result_type>::max(); }
  result_type operator()() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double Uniform() { return static_cast<double>((*this)() >> 11) * 0x1.0p-53; }
  double Normal() {
    // Box–Muller: no state carried between draws (unlike std::normal_distribution).
    const double u1 = std::max(Uniform(), 1e-300);
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }

 private:
  uint64_t state_;
};

// σ below which a detection's sigma is not reported: the estimators refuse
// a measurement of zero variance.
constexpr double kMinSigma = 1e-4;

}  // namespace

FloorShape ShapeOfObstacle(const config::ObstacleConfig& o) {
  switch (o.type) {
    case config::ObstacleType::kBox:
      return Rectangle({o.x, o.y}, o.theta, o.length, o.width);
    case config::ObstacleType::kPolygon: {
      std::vector<Eigen::Vector2d> vertices;
      for (const auto& v : o.vertices) vertices.emplace_back(v[0], v[1]);
      if (vertices.size() < 3) throw std::invalid_argument("geometric sensor: a polygon needs 3 or more vertices");
      return Polygon(std::move(vertices));
    }
    case config::ObstacleType::kDisc: {
      FloorShape shape;
      shape.disc = true;
      shape.centre = {o.x, o.y};
      shape.radius = o.radius;
      Bound(&shape);
      return shape;
    }
    case config::ObstacleType::kWall: {
      const Eigen::Vector2d from(o.from[0], o.from[1]), to(o.to[0], o.to[1]);
      const Eigen::Vector2d d = to - from;
      return Rectangle((from + to) / 2, std::atan2(d.y(), d.x()), d.norm(), o.thickness);
    }
  }
  throw std::invalid_argument("geometric sensor: unknown obstacle type");
}

FloorShape RectangleAt(const controllers::Pose& pose, double length, double width) {
  return Rectangle({pose.x, pose.y}, pose.theta, length, width);
}

bool SegmentMeets(const FloorShape& shape, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  if (!BoxesOverlap(a.cwiseMin(b), a.cwiseMax(b), shape.lo, shape.hi)) return false;
  if (shape.disc) {
    Eigen::Vector2d nearest;
    return PointSegmentDistance(shape.centre, a, b, &nearest) <= shape.radius;
  }
  // Cyrus–Beck: clip a + t (b − a), t ∈ [0, 1], by each edge's inner half-plane.
  const Eigen::Vector2d d = b - a;
  double enter = 0.0, leave = 1.0;
  const size_t n = shape.vertices.size();
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d& p = shape.vertices[k];
    const Eigen::Vector2d edge = shape.vertices[(k + 1) % n] - p;
    // Inside (counter-clockwise polygon): Cross(edge, x − p) ≥ 0.
    const double at_a = Cross(edge, a - p);
    const double rate = Cross(edge, d);
    if (rate == 0.0) {
      if (at_a < 0.0) return false;  // parallel and outside this edge
      continue;
    }
    const double t = -at_a / rate;
    if (rate > 0.0) {
      enter = std::max(enter, t);
    } else {
      leave = std::min(leave, t);
    }
    if (enter > leave) return false;
  }
  return true;
}

double NearestPoint(const FloorShape& shape, const Eigen::Vector2d& p, Eigen::Vector2d* nearest) {
  if (shape.disc) {
    const Eigen::Vector2d out = p - shape.centre;
    const double r = out.norm();
    if (r <= shape.radius) {
      *nearest = p;
      return 0.0;
    }
    *nearest = shape.centre + out * (shape.radius / r);
    return r - shape.radius;
  }
  bool inside = true;
  double best = std::numeric_limits<double>::infinity();
  const size_t n = shape.vertices.size();
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d& a = shape.vertices[k];
    const Eigen::Vector2d& b = shape.vertices[(k + 1) % n];
    inside = inside && Cross(b - a, p - a) >= 0.0;
    Eigen::Vector2d on_edge;
    const double distance = PointSegmentDistance(p, a, b, &on_edge);
    if (distance < best) {
      best = distance;
      *nearest = on_edge;
    }
  }
  if (inside) {
    *nearest = p;
    return 0.0;
  }
  return best;
}

double ShapeDistance(const FloorShape& a, const FloorShape& b) {
  Eigen::Vector2d nearest;
  if (a.disc && b.disc) return std::max(0.0, (a.centre - b.centre).norm() - a.radius - b.radius);
  if (a.disc) return std::max(0.0, NearestPoint(b, a.centre, &nearest) - a.radius);
  if (b.disc) return std::max(0.0, NearestPoint(a, b.centre, &nearest) - b.radius);
  // Two convex polygons: they overlap when an edge of one meets the other
  // (or one holds the other); else the least vertex–edge distance.
  for (size_t k = 0; k < a.vertices.size(); ++k) {
    if (SegmentMeets(b, a.vertices[k], a.vertices[(k + 1) % a.vertices.size()])) return 0.0;
  }
  if (NearestPoint(a, b.vertices.front(), &nearest) == 0.0) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& v : a.vertices) best = std::min(best, NearestPoint(b, v, &nearest));
  for (const Eigen::Vector2d& v : b.vertices) best = std::min(best, NearestPoint(a, v, &nearest));
  return best;
}

GeometricSensor::GeometricSensor(const config::ScenarioConfig& scenario)
    : params_(scenario.sensing.geometric),
      frame_loss_(scenario.sensing.corruption_fraction),
      collision_margin_(vision::ObstacleDetectorParams{}.collision_margin),
      seed_(static_cast<uint64_t>(scenario.run.seed) * 0x2545F4914F6CDD1Dull + 0x632BE59BD9B4E019ull),
      object_configs_(scenario.objects) {
  if (!(params_.min_range >= 0.0) || !(params_.max_range > params_.min_range) || !(params_.obstacle_range > 0.0) ||
      !(params_.detection_probability >= 0.0 && params_.detection_probability <= 1.0) ||
      !(params_.obstacle_sigma >= 0.0) || !(params_.bearing_sigma[0] >= 0.0 && params_.bearing_sigma[1] >= 0.0) ||
      !(params_.range_sigma[0] >= 0.0 && params_.range_sigma[1] >= 0.0)) {
    throw std::invalid_argument("geometric sensor: sensing.geometric out of range");
  }
  for (const config::RobotConfig& robot : scenario.robots) {
    RobotInfo info;
    info.id = robot.id;
    const std::string& name = robot.HasTwoBandCollar() ? robot.collar_bands.front() : robot.color;
    for (size_t c = 0; c < scenario.colors.size(); ++c) {
      if (scenario.colors[c].name == name) info.color = static_cast<int>(c);
    }
    info.collar_radius = robot.collar.radius;
    info.length = robot.truck.length;
    info.width = robot.truck.width;
    robots_.push_back(info);
  }
  for (const config::ObstacleConfig& obstacle : scenario.obstacles) obstacles_.push_back(ShapeOfObstacle(obstacle));
  cell_ = std::max(params_.max_range, params_.obstacle_range);
}

void GeometricSensor::Update(const SensedWorld& world) {
  if (world.robots.size() != robots_.size() || world.objects.size() != object_configs_.size()) {
    throw std::invalid_argument("geometric sensor: the world has " + std::to_string(world.robots.size()) +
                                " robots and " + std::to_string(world.objects.size()) + " objects, the scenario " +
                                std::to_string(robots_.size()) + " and " + std::to_string(object_configs_.size()));
  }
  poses_ = world.robots;
  objects_.clear();
  for (size_t k = 0; k < world.objects.size(); ++k) {
    objects_.push_back(RectangleAt(world.objects[k], object_configs_[k].length, object_configs_[k].width));
  }
  // The grid: cells of side max(max_range, obstacle_range) over the robots'
  // bounding box, so a robot's neighbours in range lie in its 3 × 3 cells.
  double lo_x = std::numeric_limits<double>::infinity(), lo_y = lo_x, hi_x = -lo_x, hi_y = -lo_x;
  for (const controllers::Pose& p : poses_) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    lo_x = std::min(lo_x, p.x), lo_y = std::min(lo_y, p.y), hi_x = std::max(hi_x, p.x), hi_y = std::max(hi_y, p.y);
  }
  grid_.clear();
  if (!(lo_x <= hi_x)) {
    cells_x_ = cells_y_ = 0;
    return;
  }
  cell_x0_ = static_cast<int64_t>(std::floor(lo_x / cell_));
  cell_y0_ = static_cast<int64_t>(std::floor(lo_y / cell_));
  cells_x_ = static_cast<int64_t>(std::floor(hi_x / cell_)) - cell_x0_ + 1;
  cells_y_ = static_cast<int64_t>(std::floor(hi_y / cell_)) - cell_y0_ + 1;
  grid_.assign(static_cast<size_t>(cells_x_ * cells_y_), {});
  for (size_t i = 0; i < poses_.size(); ++i) {
    const controllers::Pose& p = poses_[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    const int64_t cx = static_cast<int64_t>(std::floor(p.x / cell_)) - cell_x0_;
    const int64_t cy = static_cast<int64_t>(std::floor(p.y / cell_)) - cell_y0_;
    grid_[static_cast<size_t>(cy * cells_x_ + cx)].push_back(static_cast<int>(i));
  }
}

void GeometricSensor::Neighbours(const Eigen::Vector2d& p, double radius, std::vector<int>* out) const {
  out->clear();
  if (cells_x_ == 0) return;
  const int64_t cx = static_cast<int64_t>(std::floor(p.x() / cell_)) - cell_x0_;
  const int64_t cy = static_cast<int64_t>(std::floor(p.y() / cell_)) - cell_y0_;
  for (int64_t y = std::max<int64_t>(0, cy - 1); y <= std::min(cells_y_ - 1, cy + 1); ++y) {
    for (int64_t x = std::max<int64_t>(0, cx - 1); x <= std::min(cells_x_ - 1, cx + 1); ++x) {
      for (int k : grid_[static_cast<size_t>(y * cells_x_ + x)]) {
        const controllers::Pose& q = poses_[static_cast<size_t>(k)];
        if ((Eigen::Vector2d(q.x, q.y) - p).norm() <= radius) out->push_back(k);
      }
    }
  }
}

bool GeometricSensor::Sense(int robot, int64_t tick, omniform_msgs::detections_t* detections,
                            omniform_msgs::obstacle_t* obstacle, bool noise) const {
  if (robot < 1 || robot > static_cast<int>(robots_.size()) || poses_.size() != robots_.size()) {
    throw std::invalid_argument("geometric sensor: no robot " + std::to_string(robot) + " in this tick's world");
  }
  const size_t self = static_cast<size_t>(robot - 1);
  const controllers::Pose& pose = poses_[self];
  const Eigen::Vector2d at(pose.x, pose.y);
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const auto to_body = [&](const Eigen::Vector2d& world) {
    const Eigen::Vector2d d = world - at;
    return Eigen::Vector2d(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  };
  Draws draws(seed_, robot, tick);
  detections->robot = robot;
  detections->tick = tick;
  detections->detections.clear();
  detections->num_detections = 0;
  detections->frame_rejected = noise && draws.Uniform() < frame_loss_;
  if (detections->frame_rejected) return false;

  // Teammates in view.
  std::vector<int> near;
  Neighbours(at, params_.max_range, &near);
  std::sort(near.begin(), near.end());  // robot order: the same draws whatever the grid's
  // The teammates that may hide another, nearest first: one nearer than a
  // target hides it only if nearer (so the scan of a target stops at its
  // range), and only if its axis lies within its collar radius of the line
  // of sight. The cross product tests the latter cheaply and with a margin
  // (it can only let through more than the exact test, which decides).
  struct Occluder {
    int index;
    Eigen::Vector2d offset;  // axis − at
    double distance;         // |axis − at|, as the exact test computes it
    double reach;            // collar radius + margin
  };
  constexpr double kMargin = 1e-9;  // [m], far above the rounding of the tests' inputs
  std::vector<Occluder> occluders;
  occluders.reserve(near.size());
  for (int k : near) {
    if (static_cast<size_t>(k) == self) continue;
    const controllers::Pose& o = poses_[static_cast<size_t>(k)];
    const Eigen::Vector2d axis(o.x, o.y);
    occluders.push_back({k, axis - at, (axis - at).norm(), robots_[static_cast<size_t>(k)].collar_radius + kMargin});
  }
  std::sort(occluders.begin(), occluders.end(),
            [](const Occluder& a, const Occluder& b) { return a.distance < b.distance; });
  for (int k : near) {
    if (static_cast<size_t>(k) == self) continue;
    const controllers::Pose& q = poses_[static_cast<size_t>(k)];
    const Eigen::Vector2d target(q.x, q.y);
    const double range = (target - at).norm();
    if (range < params_.min_range || range > params_.max_range) continue;
    bool hidden = false;
    for (const FloorShape& shape : obstacles_) hidden = hidden || SegmentMeets(shape, at, target);
    for (const FloorShape& shape : objects_) hidden = hidden || SegmentMeets(shape, at, target);
    const Eigen::Vector2d sight = target - at;
    for (const Occluder& other : occluders) {
      if (hidden || other.distance >= range) break;
      if (other.index == k) continue;
      // Off the line by more than the reach, and farther than it from the
      // camera (the segment's end there): the exact test cannot pass.
      if (other.distance >= other.reach && std::abs(Cross(sight, other.offset)) >= other.reach * range) continue;
      const controllers::Pose& o = poses_[static_cast<size_t>(other.index)];
      const Eigen::Vector2d axis(o.x, o.y);
      Eigen::Vector2d on_line;
      hidden =
          PointSegmentDistance(axis, at, target, &on_line) < robots_[static_cast<size_t>(other.index)].collar_radius;
    }
    if (hidden) continue;
    // One draw for detection, two for the noise, for every teammate in view:
    // the stream stays aligned whatever the outcome.
    const double detect = draws.Uniform();
    const double bearing_noise = draws.Normal();
    const double range_noise = draws.Normal();
    if (noise && detect >= params_.detection_probability) continue;
    const Eigen::Vector2d body = to_body(target);
    const double bearing_sigma = params_.bearing_sigma[0] + params_.bearing_sigma[1] * range;
    const double range_sigma = params_.range_sigma[0] + params_.range_sigma[1] * range * range;
    omniform_msgs::detection_t d{};
    d.teammate = robots_[static_cast<size_t>(k)].id;
    d.color = static_cast<int8_t>(robots_[static_cast<size_t>(k)].color);
    d.bearing = controllers::WrapAngle(std::atan2(body.y(), body.x()) + (noise ? bearing_sigma * bearing_noise : 0.0));
    d.range = std::max(params_.min_range * 0.5, range + (noise ? range_sigma * range_noise : 0.0));
    d.bearing_sigma = std::max(kMinSigma, bearing_sigma);
    d.range_sigma = std::max(kMinSigma, range_sigma);
    d.quality = 1.0f;
    detections->detections.push_back(d);
  }
  detections->num_detections = static_cast<int16_t>(detections->detections.size());

  // The nearest obstacle point.
  obstacle->robot = robot;
  obstacle->tick = tick;
  const RobotInfo& info = robots_[self];
  const FloorShape footprint = RectangleAt(pose, info.length, info.width);
  double best = params_.obstacle_range;
  Eigen::Vector2d best_point(0, 0);
  bool found = false;
  bool collision = false;
  const Eigen::Vector2d reach(params_.obstacle_range, params_.obstacle_range);
  const auto consider = [&](const FloorShape& shape) {
    if (!BoxesOverlap(at - reach, at + reach, shape.lo, shape.hi)) return;
    Eigen::Vector2d nearest;
    const double distance = NearestPoint(shape, at, &nearest);
    if (distance <= best) {
      best = distance;
      best_point = nearest;
      found = true;
    }
    collision = collision || ShapeDistance(footprint, shape) <= collision_margin_;
  };
  for (const FloorShape& shape : obstacles_) consider(shape);
  for (size_t k = 0; k < objects_.size(); ++k) {
    if (!object_configs_[k].carried) consider(objects_[k]);
  }
  const double obstacle_noise = draws.Normal();
  obstacle->valid = found;
  obstacle->collision = collision;
  if (found) {
    Eigen::Vector2d body = to_body(best_point);
    const double distance = body.norm();
    if (noise && distance > 0.0) {
      body *= std::max(0.0, distance + params_.obstacle_sigma * obstacle_noise) / distance;
    }
    obstacle->nearest_x = body.x();
    obstacle->nearest_y = body.y();
    obstacle->distance = body.norm();
    obstacle->direction = std::atan2(body.y(), body.x());
  } else {
    obstacle->nearest_x = obstacle->nearest_y = 0.0;
    obstacle->distance = params_.obstacle_range;
    obstacle->direction = 0.0;
  }
  return true;
}

}  // namespace omniform::sim
