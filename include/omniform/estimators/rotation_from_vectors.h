#pragma once
// RotationFromVectorPairs: the closed-form solution of eq. 36,
//   min_{R ∈ SO(3)} Σ_i w_i ‖R a_i − b_i‖²,
// used by the team localizer (§V-B) to find ^iR_j from the pairs of eq. 34.
//
// Eq. 37 writes R = (MᵀM)^(−1/2) Mᵀ with M = Σ a_i b_iᵀ. With the two vector
// pairs of eq. 34 M has rank 2 at most, so MᵀM is singular and eq. 37 is
// undefined; it also cannot tell a rotation from a reflection. Here instead:
//   1. two pairs (a₁, b₁), (a₂, b₂) are completed by the cross-product pair
//      (a₁ × a₂, b₁ × b₂), which every rotation maps exactly (R(a × b) =
//      Ra × Rb) and which fixes the handedness;
//   2. every pair is normalized to unit length (equal weights, whatever the
//      scale of the translations);
//   3. M = Σ a_i b_iᵀ = U Σ Vᵀ (SVD, full rank now) and
//      R = V diag(1, 1, det(VUᵀ)) Uᵀ (Kabsch/Umeyama): the minimizer of eq. 36
//      over SO(3), equal to eq. 37's (MᵀM)^(−½)Mᵀ wherever eq. 37 is defined,
//      and a proper rotation always. (Newton's polar iteration for eq. 37 was
//      tried: no faster than Eigen's fixed-size 3×3 JacobiSVD here.)
// Degenerate input (a zero or non-finite vector, parallel a₁ ∥ a₂) is a
// status, not an exception. Dimensionless; any consistent length unit.

#include <Eigen/Core>

namespace omniform::estimators {

enum class RotationStatus {
  kOk,
  kDegenerate,  ///< zero, non-finite or parallel vectors: the rotation is not determined
};

struct RotationFit {
  RotationStatus status = RotationStatus::kDegenerate;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< identity unless kOk
  double rms_residual = 0;  ///< sqrt(mean ‖R â_i − b̂_i‖²) over the unit pairs used (0 = exact)
};

/// R with R a₁ ≈ b₁, R a₂ ≈ b₂ (steps 1–3 above). a₁ must not be parallel to
/// a₂ (nor b₁ to b₂); lengths need not match (only directions are used).
RotationFit RotationFromVectorPairs(const Eigen::Vector3d& a1, const Eigen::Vector3d& b1,
                                    const Eigen::Vector3d& a2, const Eigen::Vector3d& b2);

/// Solves eq. 36 for M = Σ w_i a_i bᵢᵀ already accumulated (step 3 alone).
/// kDegenerate if M has rank < 2 (the rotation is then not unique).
RotationFit RotationFromCorrelation(const Eigen::Matrix3d& correlation);

}  // namespace omniform::estimators
