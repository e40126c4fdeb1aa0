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

RotationFit RotationFromVectorPairs(const Eigen::Vector3d& a1, const Eigen::Vector3d& b1,
                                    const Eigen::Vector3d& a2, const Eigen::Vector3d& b2) {
  Eigen::Vector3d ua1, ub1, ua2, ub2, ua3, ub3;
  if (!Unit(a1, &ua1) || !Unit(b1, &ub1) || !Unit(a2, &ua2) || !Unit(b2, &ub2)) return RotationFit{};
  if (!Unit(ua1.cross(ua2), &ua3) || !Unit(ub1.cross(ub2), &ub3)) return RotationFit{};
  const Eigen::Matrix3d correlation =
      ua1 * ub1.transpose() + ua2 * ub2.transpose() + ua3 * ub3.transpose();
  RotationFit fit = RotationFromCorrelation(correlation);
  if (fit.status != RotationStatus::kOk) return fit;
  const double sum = (fit.rotation * ua1 - ub1).squaredNorm() + (fit.rotation * ua2 - ub2).squaredNorm() +
                     (fit.rotation * ua3 - ub3).squaredNorm();
  fit.rms_residual = std::sqrt(sum / 3.0);
  return fit;
}

}  // namespace omniform::estimators
