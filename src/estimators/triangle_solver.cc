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

}  // namespace

TriangleSolution SolveTriangle(const TeamObservations& observations, int i, int j, int k,
                               const TriangleParams& params) {
  TriangleSolution triangle;
  triangle.robots[0] = i;
  triangle.robots[1] = j;
  triangle.robots[2] = k;
  if (i == j || j == k || i == k) throw std::out_of_range("SolveTriangle: the three robots must differ");
  // Not-visible wins over invalid: an occlusion is the more useful report.
  // Each direction is normalized once, here; everything below uses the units.
  RelativePoseStatus worst = RelativePoseStatus::kOk;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      if (a == b) continue;
      const DirectionObservation& entry = observations.at(triangle.robots[a], triangle.robots[b]);
      if (!entry.seen) {
        worst = RelativePoseStatus::kNotVisible;
      } else if (!observations.UsableUnitDirection(triangle.robots[a], triangle.robots[b], &triangle.unit[a][b])) {
        if (worst == RelativePoseStatus::kOk) worst = RelativePoseStatus::kInvalidInput;
      } else {
        triangle.bearing_sigma = std::max(triangle.bearing_sigma, entry.bearing_sigma);
      }
    }
  }
  if (worst != RelativePoseStatus::kOk) {
    triangle.status = worst;
    return triangle;
  }

  // 1. Interior angles, corrected to sum to π. For unit û, |û_ab × û_ac| and
  // û_ab·û_ac are sin ψ and cos ψ (to rounding): kept for the sine rule.
  double sin_angle[3], cos_angle[3];
  double sum = 0;
  for (int v = 0; v < 3; ++v) {
    const Eigen::Vector3d& to_b = triangle.unit[v][(v + 1) % 3];
    const Eigen::Vector3d& to_c = triangle.unit[v][(v + 2) % 3];
    sin_angle[v] = to_b.cross(to_c).norm();
    cos_angle[v] = to_b.dot(to_c);
    triangle.interior_angle[v] = std::atan2(sin_angle[v], cos_angle[v]);
    sum += triangle.interior_angle[v];
  }
  triangle.angle_sum_error = sum - kPi;
  const double correction = triangle.angle_sum_error / 3.0;
  for (double& angle : triangle.interior_angle) angle -= correction;
  triangle.min_interior_angle = std::min({triangle.interior_angle[0], triangle.interior_angle[1],
                                          triangle.interior_angle[2]});
  triangle.status = RelativePoseStatus::kDegenerate;
  if (!(std::abs(triangle.angle_sum_error) <= params.max_angle_sum_error)) return triangle;

  // 2. Sine rule: unit side opposite vertex v, sin(ψ − δ) = sin ψ cos δ − cos ψ sin δ.
  const double cos_correction = std::cos(correction), sin_correction = std::sin(correction);
  double unit_side[3];
  for (int v = 0; v < 3; ++v) {
    unit_side[v] = sin_angle[v] * cos_correction - cos_angle[v] * sin_correction;
    if (!(unit_side[v] > kMinUnitSide)) return triangle;
  }

  // 3. Scale from every usable range (two per robot).
  double weighted_rd = 0, weighted_dd = 0;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) {
      if (a == b) continue;
      // Every direction is usable here: only the range is left to check.
      const DirectionObservation& entry = observations.at(triangle.robots[a], triangle.robots[b]);
      if (!entry.HasUsableRange()) continue;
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
  const double d_ab = triangle.side[c], d_ac = triangle.side[b];
  const Eigen::Vector3d& u_ab = triangle.unit[a][b];
  // Eq. 34: −^aT_b = ^aR_b ^bT_a and ^aT_c − ^aT_b = ^aR_b ^bT_c with
  // ^aT_b = d_ab û_ab, … Only directions matter to eq. 36 (unit pairs, equal
  // weights), and three of the four are the unit û already: û_ba ↦ −û_ab,
  // û_bc ↦ (d_ac û_ac − d_ab û_ab)/‖·‖.
  const Eigen::Vector3d ac_minus_ab = d_ac * triangle.unit[a][c] - d_ab * u_ab;
  const double ac_minus_ab_norm = ac_minus_ab.norm();
  RotationFit fit;
  if (ac_minus_ab_norm > kMinUnitSide * triangle.scale) {
    fit = RotationFromUnitVectorPairs(triangle.unit[b][a], -u_ab, triangle.unit[b][c], ac_minus_ab / ac_minus_ab_norm);
  }
  if (fit.status != RotationStatus::kOk || !(fit.rms_residual <= params.max_rotation_residual)) {
    pose.status = RelativePoseStatus::kDegenerate;
    return pose;
  }
  pose.rotation = fit.rotation;
  pose.translation = d_ab * u_ab;
  const double relative_scale_sigma = triangle.scale_sigma / triangle.scale;  // both small: no overflow
  pose.position_sigma = d_ab * std::sqrt(relative_scale_sigma * relative_scale_sigma + Square(triangle.bearing_sigma));
  pose.heading_sigma = std::sqrt(2.0) * triangle.bearing_sigma;
  return pose;
}

RelativePose SolvePair(const TeamObservations& observations, int a, int b) {
  RelativePose pose;
  if (!observations.at(a, b).seen || !observations.at(b, a).seen) return pose;  // kNotVisible
  pose.status = RelativePoseStatus::kInvalidInput;
  Eigen::Vector3d u_ab, u_ba;
  if (!observations.UsableUnitDirection(a, b, &u_ab) || !observations.UsableUnitDirection(b, a, &u_ba)) return pose;
  if (std::hypot(u_ab.x(), u_ab.y()) < 1e-9 || std::hypot(u_ba.x(), u_ba.y()) < 1e-9) return pose;
  double weight_sum = 0, weighted_range = 0;
  for (const auto& [from, to] : {std::pair<int, int>{a, b}, std::pair<int, int>{b, a}}) {
    const DirectionObservation& entry = observations.at(from, to);
    if (!entry.HasUsableRange()) continue;  // both directions are usable here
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
