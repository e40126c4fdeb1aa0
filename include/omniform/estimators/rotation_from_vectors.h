#pragma once
// RotationFromVectorPairs: the closed-form solution of eq. 36,
//   min_{R ∈ SO(3)} Σ_i w_i ‖R a_i − b_i‖²,
// used by the team localizer (§V-B) to find ^iR_j from the pairs of eq. 34.
//
// Eq. 37 writes R = (MᵀM)^(−1/2) Mᵀ with M = Σ a_i b_iᵀ. With the two vector
// pairs of eq. 34 M has rank 2 at most, so MᵀM is singular and eq. 37 is
// undefined; it also cannot tell a rotation from a reflection. Here instead
// the pairs are normalized to unit length (equal weights, whatever the scale
// of the translations), completed by the cross-product pair (n_a, n_b) =
// (a₁ × a₂, b₁ × b₂)/‖·‖ — which every rotation maps exactly and which fixes
// the handedness — and eq. 36 over these three unit pairs is solved exactly,
// without iteration (Markley's two-observation solution of Wahba's problem):
//   1. orthonormal frames A = [a₁, n_a × a₁, n_a], B = [b₁, n_b × b₁, n_b];
//      in them a₂, b₂ are planar, at angles γ_a, γ_b ∈ (0, π) from a₁, b₁;
//   2. the minimizer maps n_a to n_b and turns the plane by the angle φ that
//      maximizes Σ b_iᵀ R a_i over the in-plane pairs:
//        (cos φ, sin φ) ∝ (Σ p_a·p_b, Σ p_a × p_b) = (1 + cos(γ_b − γ_a), sin(γ_b − γ_a)),
//      i.e. φ = (γ_b − γ_a)/2, the bisector;
//   3. R = B Rz(φ) Aᵀ.
// Why this is the global minimizer over SO(3) (not only over rotations that
// map n_a to n_b): write R = Q R₀ with R₀ = B Aᵀ, and split Q in the basis of
// B into the in-plane 2×2 block Q₂ and q₃₃. For Q ∈ SO(3), q₃₃ = det Q₂ and
// Q₂ has singular values {1, |q₃₃|} (Q equals its cofactor matrix; CS
// decomposition). The objective is tr(Q₂ M₂) + q₃₃ with M₂ the 2×2 in-plane
// correlation, whose determinant is positive because both pairs turn the same
// way about n_b (γ_a, γ_b ∈ (0, π)); by von Neumann's trace inequality the
// maximum σ₁ + σ₂ + 1 is reached only at q₃₃ = 1, Q₂ the 2-D rotation of step 2.
// So R is exactly what an SVD of M = Σ a_i b_iᵀ (three pairs) with the
// determinant check R = V diag(1, 1, det VUᵀ) Uᵀ (Kabsch/Umeyama) returns, and
// eq. 37 wherever eq. 37 is defined — in closed form (no Jacobi sweeps), a
// proper rotation by construction (a product of rotations), full 3-D (robots
// need not be level). RotationFromCorrelation keeps the SVD for a correlation
// accumulated from any number of pairs; the tests check both against each
// other.
// Degenerate input (a zero or non-finite vector, parallel a₁ ∥ a₂ or b₁ ∥ b₂)
// is a status, not an exception. Dimensionless; any consistent length unit.

#include <Eigen/Core>

namespace omniform::estimators {

enum class RotationStatus {
  kOk,
  kDegenerate,  ///< zero, non-finite or parallel vectors: the rotation is not determined
};

struct RotationFit {
  RotationStatus status = RotationStatus::kDegenerate;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< identity unless kOk
  double rms_residual = 0;  ///< sqrt(mean ‖R â_i − b̂_i‖²) over the three unit pairs (0 = exact)
};

/// R with R a₁ ≈ b₁, R a₂ ≈ b₂ (steps 1–3 above). a₁ must not be parallel to
/// a₂ (nor b₁ to b₂); lengths need not match (only directions are used).
RotationFit RotationFromVectorPairs(const Eigen::Vector3d& a1, const Eigen::Vector3d& b1,
                                    const Eigen::Vector3d& a2, const Eigen::Vector3d& b2);

/// The same for vectors the caller has already normalized (precondition:
/// unit length to rounding, not checked; a non-finite or parallel pair is
/// still kDegenerate). Saves the four normalizations.
RotationFit RotationFromUnitVectorPairs(const Eigen::Vector3d& a1, const Eigen::Vector3d& b1,
                                        const Eigen::Vector3d& a2, const Eigen::Vector3d& b2);

/// Solves eq. 36 for M = Σ w_i a_i bᵢᵀ already accumulated, any number of
/// pairs: SVD M = U Σ Vᵀ, R = V diag(1, 1, det VUᵀ) Uᵀ (Kabsch/Umeyama).
/// kDegenerate if M has rank < 2 (the rotation is then not unique).
RotationFit RotationFromCorrelation(const Eigen::Matrix3d& correlation);

}  // namespace omniform::estimators
