// The path a movable object should follow (object_path.h).
#include "omniform/report/object_path.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace omniform::report {

namespace {

constexpr double kMaxSamples = 1e6;

}  // namespace

std::vector<controllers::Pose> SampleLeaderReference(const controllers::LeaderReference& reference, double step) {
  const double duration = reference.Duration();
  step = std::max(step, duration / kMaxSamples);
  const auto count = static_cast<size_t>(std::floor(duration / step));
  std::vector<controllers::Pose> samples;
  samples.reserve(count + 2);
  for (size_t i = 0; i <= count; ++i) samples.push_back(reference.At(static_cast<double>(i) * step).pose);
  if (static_cast<double>(count) * step < duration) samples.push_back(reference.At(duration).pose);
  return samples;
}

std::vector<controllers::BodyPoint> ObjectReferencePath(const std::vector<controllers::Pose>& sampled_reference,
                                                        const controllers::Pose& leader_start,
                                                        const config::ObjectConfig& object) {
  // o in robot 1's start frame.
  const double dx = object.x - leader_start.x, dy = object.y - leader_start.y;
  const double c0 = std::cos(leader_start.theta), s0 = std::sin(leader_start.theta);
  const double ox = c0 * dx + s0 * dy, oy = -s0 * dx + c0 * dy;
  std::vector<controllers::BodyPoint> path;
  path.reserve(sampled_reference.size());
  for (const controllers::Pose& g : sampled_reference) {
    const double c = std::cos(g.theta), s = std::sin(g.theta);
    path.push_back({g.x + c * ox - s * oy, g.y + s * ox + c * oy});
  }
  return path;
}

double DistanceToPolyline(const controllers::BodyPoint& point, const std::vector<controllers::BodyPoint>& polyline) {
  if (polyline.size() == 1) return std::hypot(point.x - polyline[0].x, point.y - polyline[0].y);
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < polyline.size(); ++i) {
    const controllers::BodyPoint& a = polyline[i];
    const controllers::BodyPoint& b = polyline[i + 1];
    const double ex = b.x - a.x, ey = b.y - a.y;
    const double length_squared = ex * ex + ey * ey;
    double u = 0.0;
    if (length_squared > 0.0) u = std::clamp(((point.x - a.x) * ex + (point.y - a.y) * ey) / length_squared, 0.0, 1.0);
    best = std::min(best, std::hypot(point.x - (a.x + u * ex), point.y - (a.y + u * ey)));
  }
  return best;
}

}  // namespace omniform::report
