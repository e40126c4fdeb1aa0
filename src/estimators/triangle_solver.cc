#include "omniform/estimators/triangle_solver.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "omniform/estimators/angles.h"
#include "omniform/estimators/rotation_from_vectors.h"

namespace omniform::estimators {
namespace {

// Unit-scale sides (sin ψ) below this are a collinear or coincident triple.
constexpr double kMinUnitSide = 1e-9;

double Square(double x) { return x * x; }

RelativePoseStatus DirectionStatus(const TeamObservations& observations, int a, int b) {
  if (!observations.at(a, b).seen) return RelativePoseStatus::kNotVisible;
  if (!observations.DirectionUsable(a, b)) return RelativePoseStatus::kInvalidInput;
  return RelativePoseStatus::kOk;
}

}  // namespace

TriangleSolution SolveTriangle(const TeamObservations& observations, int i, int j, int k,
                               const TriangleParams& params) {
  TriangleSolution triangle;
  triangle.robots[0] = i;
  triangle.robots[1] = j;
  triangle.robots[2] = k;
  if (i == j || j == k || i == k) throw std::out_of_range("SolveTriangle: the three robots must differ");
  // Not-visible wins over invalid: an occlusion is the more useful report.
  RelativePoseStatus worst = RelativePoseStatus::kOk;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      if (a == b) continue;
      const RelativePoseStatus status = DirectionStatus(observations, triangle.robots[a], triangle.robots[b]);
      if (status == RelativePoseStatus::kNotVisible) worst = status;
      if (status == RelativePoseStatus::kInvalidInput && worst == RelativePoseStatus::kOk) worst = status;
      if (status == RelativePoseStatus::kOk) {
        triangle.unit[a][b] = observations.UnitDirection(triangle.robots[a], triangle.robots[b]);
        triangle.bearing_sigma =
            std::max(triangle.bearing_sigma, observations.at(triangle.robots[a], triangle.robots[b]).bearing_sigma);
      }
    }
  }
  if (worst != RelativePoseStatus::kOk) {
    triangle.status = worst;
    return triangle;
  }

  // 1. Interior angles, corrected to sum to π.
  double sum = 0;
  for (int v = 0; v < 3; ++v) {
    const Eigen::Vector3d& to_b = triangle.unit[v][(v + 1) % 3];
    const Eigen::Vector3d& to_c = triangle.unit[v][(v + 2) % 3];
    triangle.interior_angle[v] = std::atan2(to_b.cross(to_c).norm(), to_b.dot(to_c));
    sum += triangle.interior_angle[v];
  }
  triangle.angle_sum_error = sum - kPi;
  for (double& angle : triangle.interior_angle) angle -= triangle.angle_sum_error / 3.0;
  triangle.min_interior_angle = std::min({triangle.interior_angle[0], triangle.interior_angle[1],
                                          triangle.interior_angle[2]});
  triangle.status = RelativePoseStatus::kDegenerate;
  if (!(std::abs(triangle.angle_sum_error) <= params.max_angle_sum_error)) return triangle;

  // 2. Sine rule: unit side opposite vertex v.
  double unit_side[3];
  for (int v = 0; v < 3; ++v) {
    unit_side[v] = std::sin(triangle.interior_angle[v]);
    if (!(unit_side[v] > kMinUnitSide)) return triangle;
  }

  // 3. Scale from every usable range (two per robot).
  double weighted_rd = 0, weighted_dd = 0;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      if (a == b || !observations.RangeUsable(triangle.robots[a], triangle.robots[b])) continue;
      const DirectionObservation& entry = observations.at(triangle.robots[a], triangle.robots[b]);
      const double d = unit_side[3 - a - b];
      const double w = 1.0 / Square(entry.range_sigma);
      weighted_rd += w * entry.range * d;
      weighted_dd += w * d * d;
    }
  }
  if (!(weighted_dd > 0) || !std::isfinite(weighted_rd / weighted_dd)) {
    triangle.status = RelativePoseStatus::kInvalidInput;
    return triangle;
  }
  triangle.scale = weighted_rd / weighted_dd;
  triangle.scale_sigma = 1.0 / std::sqrt(weighted_dd);
  if (!(triangle.scale > 0)) return triangle;  // kDegenerate
  for (int v = 0; v < 3; ++v) triangle.side[v] = triangle.scale * unit_side[v];
  triangle.status = RelativePoseStatus::kOk;
  return triangle;
}

RelativePose TriangleEdgePose(const TriangleSolution& triangle, int a, int b, const TriangleParams& params) {
  if (a < 0 || a > 2 || b < 0 || b > 2 || a == b) throw std::out_of_range("TriangleEdgePose: vertices 0..2, a != b");
  RelativePose pose;
  pose.status = triangle.status;
  if (triangle.status != RelativePoseStatus::kOk) return pose;
  const int c = 3 - a - b;
  const double d_ab = triangle.side[c], d_ac = triangle.side[b], d_bc = triangle.side[a];
  const Eigen::Vector3d t_ab = d_ab * triangle.unit[a][b];
  const Eigen::Vector3d t_ac = d_ac * triangle.unit[a][c];
  const Eigen::Vector3d t_ba = d_ab * triangle.unit[b][a];
  const Eigen::Vector3d t_bc = d_bc * triangle.unit[b][c];
  // Eq. 34: −^aT_b = ^aR_b ^bT_a and ^aT_c − ^aT_b = ^aR_b ^bT_c.
  const RotationFit fit = RotationFromVectorPairs(t_ba, -t_ab, t_bc, t_ac - t_ab);
  if (fit.status != RotationStatus::kOk || !(fit.rms_residual <= params.max_rotation_residual)) {
    pose.status = RelativePoseStatus::kDegenerate;
    return pose;
  }
  pose.rotation = fit.rotation;
  pose.translation = t_ab;
  pose.position_sigma = d_ab * std::hypot(triangle.scale_sigma / triangle.scale, triangle.bearing_sigma);
  pose.heading_sigma = std::sqrt(2.0) * triangle.bearing_sigma;
  return pose;
}

RelativePose SolvePair(const TeamObservations& observations, int a, int b) {
  RelativePose pose;
  const RelativePoseStatus ab = DirectionStatus(observations, a, b);
  const RelativePoseStatus ba = DirectionStatus(observations, b, a);
  if (ab == RelativePoseStatus::kNotVisible || ba == RelativePoseStatus::kNotVisible) return pose;
  pose.status = RelativePoseStatus::kInvalidInput;
  if (ab != RelativePoseStatus::kOk || ba != RelativePoseStatus::kOk) return pose;
  const Eigen::Vector3d u_ab = observations.UnitDirection(a, b), u_ba = observations.UnitDirection(b, a);
  if (std::hypot(u_ab.x(), u_ab.y()) < 1e-9 || std::hypot(u_ba.x(), u_ba.y()) < 1e-9) return pose;
  double weight_sum = 0, weighted_range = 0;
  for (const auto& [from, to] : {std::pair<int, int>{a, b}, std::pair<int, int>{b, a}}) {
    if (!observations.RangeUsable(from, to)) continue;
    const DirectionObservation& entry = observations.at(from, to);
    const double w = 1.0 / Square(entry.range_sigma);
    weight_sum += w;
    weighted_range += w * entry.range;
  }
  if (!(weight_sum > 0)) return pose;
  const double range = weighted_range / weight_sum;
  if (!std::isfinite(range) || range < 1e-9) {
    pose.status = RelativePoseStatus::kDegenerate;
    return pose;
  }
  const double bearing_ab = std::atan2(u_ab.y(), u_ab.x());
  const double bearing_ba = std::atan2(u_ba.y(), u_ba.x());
  const double heading = WrapAngle(bearing_ab + kPi - bearing_ba);
  pose.translation = Eigen::Vector3d(range * std::cos(bearing_ab), range * std::sin(bearing_ab), 0.0);
  pose.rotation << std::cos(heading), -std::sin(heading), 0, std::sin(heading), std::cos(heading), 0, 0, 0, 1;
  const double sigma_ab = observations.at(a, b).bearing_sigma, sigma_ba = observations.at(b, a).bearing_sigma;
  pose.position_sigma = std::hypot(1.0 / std::sqrt(weight_sum), range * sigma_ab);
  pose.heading_sigma = std::hypot(sigma_ab, sigma_ba);
  pose.status = RelativePoseStatus::kOk;
  return pose;
}

}  // namespace omniform::estimators
