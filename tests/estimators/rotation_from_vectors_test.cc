// RotationFromVectorPairs: the closed form of eq. 36 that replaces eq. 37
// (singular with two vector pairs) — exactness, handedness, degeneracy, and
// agreement with the SVD solution with determinant check (Kabsch/Umeyama).
#include "omniform/estimators/rotation_from_vectors.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

namespace omniform::estimators {
namespace {

constexpr double kTwoPi = 6.283185307179586;

Eigen::Matrix3d RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  return q.normalized().toRotationMatrix();
}

Eigen::Vector3d RandomVector(std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  return Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
}

TEST(RotationFromVectorPairs, RecoversARandomRotationFromTwoPairs) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Matrix3d R = RandomRotation(rng);
    const Eigen::Vector3d a1 = RandomVector(rng), a2 = RandomVector(rng);
    // Lengths differ on purpose (only directions count).
    const RotationFit fit = RotationFromVectorPairs(a1, 2.0 * R * a1, a2, 0.5 * R * a2);
    ASSERT_EQ(fit.status, RotationStatus::kOk);
    EXPECT_LT((fit.rotation - R).cwiseAbs().maxCoeff(), 1e-12) << "trial " << trial;
    EXPECT_LT(fit.rms_residual, 1e-12);
  }
}

TEST(RotationFromVectorPairs, SolvesThePlanarCaseWhereEquation37IsSingular) {
  // Two in-plane pairs, as the localizer has for robots on a floor: M = Σ a bᵀ
  // has rank 2, so MᵀM is singular and (MᵀM)^(−1/2) does not exist.
  const double theta = 0.7;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d a1(1.0, 0.2, 0.0), a2(-0.3, 0.8, 0.0);
  const Eigen::Matrix3d M = a1 * (R * a1).transpose() + a2 * (R * a2).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(M.transpose() * M);
  EXPECT_LT(eigen.eigenvalues().minCoeff(), 1e-14 * eigen.eigenvalues().maxCoeff());
  const RotationFit fit = RotationFromVectorPairs(a1, R * a1, a2, R * a2);
  ASSERT_EQ(fit.status, RotationStatus::kOk);
  EXPECT_LT((fit.rotation - R).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(RotationFromVectorPairs, AlwaysReturnsAProperRotation) {
  // A reflection's correlation: the unconstrained orthogonal fit has det −1.
  const RotationFit fit = RotationFromCorrelation(Eigen::Vector3d(3.0, 2.0, -1.0).asDiagonal());
  ASSERT_EQ(fit.status, RotationStatus::kOk);
  EXPECT_NEAR(fit.rotation.determinant(), 1.0, 1e-12);
  EXPECT_LT((fit.rotation * fit.rotation.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  // Mirrored data through the pair interface: still det +1.
  const Eigen::Matrix3d mirror = Eigen::Vector3d(1.0, 1.0, -1.0).asDiagonal();
  const Eigen::Vector3d a1(1.0, 0.0, 0.3), a2(0.0, 1.0, 0.5);
  const RotationFit mirrored = RotationFromVectorPairs(a1, mirror * a1, a2, mirror * a2);
  ASSERT_EQ(mirrored.status, RotationStatus::kOk);
  EXPECT_NEAR(mirrored.rotation.determinant(), 1.0, 1e-12);
}

TEST(RotationFromVectorPairs, IsTheLeastSquaresRotationForNoisyPairs) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Matrix3d R = RandomRotation(rng);
    const Eigen::Vector3d a1 = RandomVector(rng).normalized(), a2 = RandomVector(rng).normalized();
    const Eigen::Vector3d b1 = (R * a1 + Eigen::Vector3d(noise(rng), noise(rng), noise(rng))).normalized();
    const Eigen::Vector3d b2 = (R * a2 + Eigen::Vector3d(noise(rng), noise(rng), noise(rng))).normalized();
    const RotationFit fit = RotationFromVectorPairs(a1, b1, a2, b2);
    ASSERT_EQ(fit.status, RotationStatus::kOk);
    const Eigen::Vector3d a3 = a1.cross(a2).normalized(), b3 = b1.cross(b2).normalized();
    auto cost = [&](const Eigen::Matrix3d& Q) {
      return (Q * a1 - b1).squaredNorm() + (Q * a2 - b2).squaredNorm() + (Q * a3 - b3).squaredNorm();
    };
    // Eq. 37 where it is defined (M = Σ a bᵀ of the three pairs, full rank):
    // R = (MᵀM)^(−½)Mᵀ, computed here by an eigen-decomposition.
    const Eigen::Matrix3d M = a1 * b1.transpose() + a2 * b2.transpose() + a3 * b3.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(M.transpose() * M);
    const Eigen::Matrix3d equation37 = eigen.operatorInverseSqrt() * M.transpose();
    EXPECT_LT((equation37 - fit.rotation).cwiseAbs().maxCoeff(), 1e-9);
    // Eq. 36's objective over the three pairs: no small rotation of the
    // answer does better.
    for (int axis = 0; axis < 3; ++axis) {
      for (double angle : {-1e-3, 1e-3}) {
        const Eigen::Matrix3d nudge = Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
        EXPECT_GE(cost(nudge * fit.rotation), cost(fit.rotation));
      }
    }
  }
}

// The reference: eq. 36 over the three unit pairs (two plus the cross
// product) solved by SVD with the determinant check.
RotationFit KabschReference(const Eigen::Vector3d& a1, const Eigen::Vector3d& b1, const Eigen::Vector3d& a2,
                            const Eigen::Vector3d& b2) {
  const Eigen::Vector3d ua1 = a1.normalized(), ub1 = b1.normalized(), ua2 = a2.normalized(), ub2 = b2.normalized();
  const Eigen::Vector3d ua3 = ua1.cross(ua2).normalized(), ub3 = ub1.cross(ub2).normalized();
  RotationFit fit = RotationFromCorrelation(ua1 * ub1.transpose() + ua2 * ub2.transpose() + ua3 * ub3.transpose());
  fit.rms_residual = std::sqrt(((fit.rotation * ua1 - ub1).squaredNorm() + (fit.rotation * ua2 - ub2).squaredNorm() +
                                (fit.rotation * ua3 - ub3).squaredNorm()) / 3.0);
  return fit;
}

TEST(RotationFromVectorPairs, ClosedFormEqualsTheSvdSolutionIn3DAndInThePlane) {
  // The closed form claims to be the global minimizer over SO(3) (header), so
  // it must equal the SVD answer, not just be close: 1e-12 on unit-size
  // entries is rounding of a few dozen flops. Noise up to 1 (vectors of unit
  // length) makes the pairs grossly inconsistent, which is where a closed
  // form restricted to normal-to-normal rotations would differ from the SVD if
  // the optimality argument were wrong.
  std::mt19937 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  int compared = 0;
  double worst = 0, worst_residual = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const bool planar = trial % 2 == 1;
    const double noise = trial % 3 == 0 ? 0.0 : trial % 3 == 1 ? 0.05 : 1.0;
    const Eigen::Matrix3d R = planar ? Eigen::AngleAxisd(kTwoPi * (normal(rng)), Eigen::Vector3d::UnitZ()).toRotationMatrix()
                                     : RandomRotation(rng);
    Eigen::Vector3d a1 = RandomVector(rng), a2 = RandomVector(rng);
    Eigen::Vector3d e1 = noise * RandomVector(rng), e2 = noise * RandomVector(rng);
    if (planar) {
      a1.z() = a2.z() = e1.z() = e2.z() = 0;
    }
    const Eigen::Vector3d b1 = R * a1.normalized() + e1, b2 = R * a2.normalized() + e2;
    const Eigen::Vector3d ua1 = a1.normalized(), ua2 = a2.normalized(), ub1 = b1.normalized(), ub2 = b2.normalized();
    // Skip nearly parallel pairs (the rotation is ill-conditioned there, for
    // both methods alike); DegenerateInputIsAStatus covers exactly parallel.
    if (ua1.cross(ua2).norm() < 0.05 || ub1.cross(ub2).norm() < 0.05) continue;
    const RotationFit fit = RotationFromVectorPairs(a1, b1, a2, b2);
    const RotationFit reference = KabschReference(a1, b1, a2, b2);
    ASSERT_EQ(fit.status, RotationStatus::kOk);
    ASSERT_EQ(reference.status, RotationStatus::kOk);
    worst = std::max(worst, (fit.rotation - reference.rotation).cwiseAbs().maxCoeff());
    worst_residual = std::max(worst_residual, std::abs(fit.rms_residual - reference.rms_residual));
    EXPECT_NEAR(fit.rotation.determinant(), 1.0, 1e-12);
    ++compared;
  }
  std::printf("closed form vs SVD over %d pairs: worst entry %.1e, worst residual %.1e\n", compared, worst,
              worst_residual);
  EXPECT_GT(compared, 2000);
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(worst_residual, 1e-12);
}

TEST(RotationFromVectorPairs, UnitVariantEqualsTheGeneralOne) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d a1 = RandomVector(rng), a2 = RandomVector(rng), b1 = RandomVector(rng),
                          b2 = RandomVector(rng);
    const RotationFit general = RotationFromVectorPairs(a1, b1, a2, b2);
    const RotationFit unit =
        RotationFromUnitVectorPairs(a1.normalized(), b1.normalized(), a2.normalized(), b2.normalized());
    ASSERT_EQ(general.status, RotationStatus::kOk);
    ASSERT_EQ(unit.status, RotationStatus::kOk);
    EXPECT_LT((general.rotation - unit.rotation).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_EQ(general.rms_residual, unit.rms_residual);
  }
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(RotationFromUnitVectorPairs(x, y, x, y).status, RotationStatus::kDegenerate);  // parallel
  EXPECT_EQ(RotationFromUnitVectorPairs(x, y, y, Eigen::Vector3d(nan, 0, 0)).status, RotationStatus::kDegenerate);
}

TEST(RotationFromVectorPairs, ReportsTheResidualOfTheThreeUnitPairs) {
  // b₂ turned by 0.2 rad in the plane away from its exact image: the fit
  // splits the difference (φ bisects), so each in-plane pair is off by 0.1 rad.
  const Eigen::Vector3d a1(1, 0, 0), a2(0, 1, 0);
  const Eigen::Vector3d b1 = a1, b2 = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()) * a2;
  const RotationFit fit = RotationFromVectorPairs(a1, b1, a2, b2);
  ASSERT_EQ(fit.status, RotationStatus::kOk);
  const double chord = 2 * std::sin(0.05);  // ‖R â − b̂‖ for a 0.1 rad miss
  EXPECT_NEAR(fit.rms_residual, std::sqrt(2 * chord * chord / 3), 1e-15);
  const Eigen::Matrix3d half = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_LT((fit.rotation - half).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(RotationFromVectorPairs, DegenerateInputIsAStatus) {
  const Eigen::Vector3d a(1.0, 0.0, 0.0), b(0.0, 1.0, 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(RotationFromVectorPairs(Eigen::Vector3d::Zero(), a, b, b).status, RotationStatus::kDegenerate);
  EXPECT_EQ(RotationFromVectorPairs(a, a, Eigen::Vector3d(nan, 0, 0), b).status, RotationStatus::kDegenerate);
  EXPECT_EQ(RotationFromVectorPairs(a, b, 2.0 * a, 3.0 * b).status, RotationStatus::kDegenerate);  // parallel
  const RotationFit fit = RotationFromCorrelation(Eigen::Matrix3d::Zero());
  EXPECT_EQ(fit.status, RotationStatus::kDegenerate);
  EXPECT_TRUE(fit.rotation.isIdentity());
}

}  // namespace
}  // namespace omniform::estimators
