#include "omniform/estimators/rotation_from_vectors.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <cmath>

namespace omniform::estimators {
namespace {

// Relative size under which a vector or a singular value counts as zero.
constexpr double kTiny = 1e-12;

bool Unit(const Eigen::Vector3d& v, Eigen::Vector3d* unit) {
  const double norm = v.norm();
  if (!std::isfinite(norm) || norm < kTiny) return false;
  *unit = v / norm;
  return true;
}

}  // namespace

RotationFit RotationFromCorrelation(const Eigen::Matrix3d& correlation) {
  RotationFit fit;
  if (!correlation.allFinite()) return fit;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(correlation, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d singular = svd.singularValues();
  if (!(singular(0) > 0) || singular(1) < kTiny * singular(0)) return fit;
  const Eigen::Matrix3d U = svd.matrixU(), V = svd.matrixV();
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (V * U.transpose()).determinant() < 0 ? -1.0 : 1.0;
  fit.rotation = V * D * U.transpose();
  fit.status = RotationStatus::kOk;
  return fit;
}

RotationFit RotationFromUnitVectorPairs(const Eigen::Vector3d& a1, const Eigen::Vector3d& b1,
                                        const Eigen::Vector3d& a2, const Eigen::Vector3d& b2) {
  // 1. Frames [x, y, n]: x the first vector, n = (x × second)/sin γ, y = n × x.
  // In them the first vector is (1, 0) and the second (cos γ, sin γ), with
  // cos γ = a₁·a₂ and sin γ = ‖a₁ × a₂‖ (> 0 unless parallel).
  const Eigen::Vector3d cross_a = a1.cross(a2), cross_b = b1.cross(b2);
  const double sin_a = cross_a.norm(), sin_b = cross_b.norm();
  if (!(sin_a >= kTiny && sin_b >= kTiny) || !std::isfinite(sin_a) || !std::isfinite(sin_b)) return RotationFit{};
  const Eigen::Vector3d normal_a = cross_a * (1.0 / sin_a), normal_b = cross_b * (1.0 / sin_b);
  const Eigen::Vector3d y_a = normal_a.cross(a1), y_b = normal_b.cross(b1);
  const double cos_a = a1.dot(a2), cos_b = b1.dot(b2);
  // 2. Best in-plane turn: (cos φ, sin φ) ∝ (Σ p_a·p_b, Σ p_a × p_b).
  const double dot_sum = 1.0 + cos_a * cos_b + sin_a * sin_b;  // 1 + cos(γ_b − γ_a)
  const double cross_sum = cos_a * sin_b - sin_a * cos_b;      // sin(γ_b − γ_a)
  // 2 cos((γ_b − γ_a)/2) > 0 (header); both sums are in [−2, 2]: no overflow.
  const double length = std::sqrt(dot_sum * dot_sum + cross_sum * cross_sum);
  if (!(length > kTiny)) return RotationFit{};
  const double cos_phi = dot_sum / length, sin_phi = cross_sum / length;
  // 3. R = B Rz(φ) Aᵀ, as three outer products of the columns.
  const Eigen::Vector3d turned_x = cos_phi * b1 + sin_phi * y_b;
  const Eigen::Vector3d turned_y = cos_phi * y_b - sin_phi * b1;
  RotationFit fit;
  fit.rotation.noalias() = turned_x * a1.transpose();
  fit.rotation.noalias() += turned_y * y_a.transpose();
  fit.rotation.noalias() += normal_b * normal_a.transpose();
  // Residual in the plane (the normal pair is mapped exactly).
  const double r1_x = cos_phi - 1.0, r1_y = sin_phi;
  const double r2_x = cos_phi * cos_a - sin_phi * sin_a - cos_b, r2_y = sin_phi * cos_a + cos_phi * sin_a - sin_b;
  fit.rms_residual = std::sqrt((r1_x * r1_x + r1_y * r1_y + r2_x * r2_x + r2_y * r2_y) / 3.0);
  fit.status = RotationStatus::kOk;
  return fit;
}

RotationFit RotationFromVectorPairs(const Eigen::Vector3d& a1, const Eigen::Vector3d& b1,
                                    const Eigen::Vector3d& a2, const Eigen::Vector3d& b2) {
  Eigen::Vector3d ua1, ub1, ua2, ub2;
  if (!Unit(a1, &ua1) || !Unit(b1, &ub1) || !Unit(a2, &ua2) || !Unit(b2, &ub2)) return RotationFit{};
  return RotationFromUnitVectorPairs(ua1, ub1, ua2, ub2);
}

}  // namespace omniform::estimators
