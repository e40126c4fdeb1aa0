#pragma once
// An exact solver for the small quadratic programs of the safety filter
// (docs/DESIGN.md "Safety filter"): two variables, a handful of linear
// inequality constraints,
//
//     minimize ||u − u_nominal||²   subject to   a_k · u ≥ b_k,  k = 1..m,
//
// i.e. the Euclidean projection of u_nominal onto a convex polygon (possibly
// unbounded). The Hessian is the identity, so the optimum is unique when the
// polygon is not empty, and by the KKT conditions in the plane its active set
// is empty (u_nominal itself), one line (the projection of u_nominal onto it)
// or two non-parallel lines (their intersection). The solver enumerates those
// candidates — the unconstrained point, every single-constraint projection,
// every pair vertex — and returns the feasible one of least cost: exact, no
// iterations. Only candidates that can be optimal are checked: a projection
// onto a constraint u_nominal violates, a vertex of two constraints at least
// one of which u_nominal violates (at the optimum u* ≠ u_nominal,
// |u* − u_nominal|² = Σ λ_k (b_k − a_k · u_nominal) with λ ≥ 0 on the
// active set, so some active k is violated) with both multipliers ≥ 0, and
// none that costs more than the best feasible one found: O(v m²) for v
// violated constraints.
//
// Units are the caller's; the solver is scale-aware only through its
// feasibility tolerance (PlanarQpParams).

#include <vector>

#include <Eigen/Core>

namespace omniform::safety {

/// One constraint a · u ≥ b.
struct LinearConstraint {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  double b = 0.0;
};

struct PlanarQpParams {
  /// A point satisfies a · u ≥ b when a · u ≥ b − feasibility_tolerance · max(1, |a|, |b|):
  /// absorbs the rounding of a projection or a 2×2 solve (≈ 1e-15 relative).
  double feasibility_tolerance = 1e-9;
  /// Two constraints are parallel, and give no vertex, when |a_i × a_j| ≤
  /// parallel_tolerance · |a_i| |a_j| (the sine of their angle).
  double parallel_tolerance = 1e-12;
  /// Infeasible: search every candidate for the least-violating one (below,
  /// O(m³)); false: `u` is u_nominal, for a caller with a fallback of its own.
  bool least_violating = true;
};

enum class PlanarQpStatus {
  kOptimal,     ///< `u` is the unique minimizer
  kInfeasible,  ///< no point satisfies every constraint; `u` is the fallback below
  kInvalid,     ///< a non-finite u_nominal or constraint; `u` is zero
};

struct PlanarQpResult {
  PlanarQpStatus status = PlanarQpStatus::kInvalid;
  /// The minimizer; when infeasible, the least-violating candidate: among the
  /// enumerated points (unconstrained, projections, vertices) the one whose
  /// largest violation max_k (b_k − a_k · u) / |a_k| is smallest (a defined
  /// point, not the minimax optimum); zero when invalid.
  Eigen::Vector2d u = Eigen::Vector2d::Zero();
  double cost = 0.0;      ///< ||u − u_nominal||²
  int active_count = 0;   ///< constraints holding with equality (within the tolerance) at u
  double max_violation = 0.0;  ///< max_k (b_k − a_k · u) / |a_k|, ≤ 0 up to rounding when optimal
};

/// Solves the problem above. Constraints with a = 0 are satisfied when
/// b ≤ tolerance and make the problem infeasible otherwise. Never throws.
PlanarQpResult SolvePlanarQp(const Eigen::Vector2d& u_nominal, const std::vector<LinearConstraint>& constraints,
                             const PlanarQpParams& params = {});

/// The same on a caller's array (no allocation): the form the filter's hot path uses.
PlanarQpResult SolvePlanarQp(const Eigen::Vector2d& u_nominal, const LinearConstraint* constraints, int count,
                             const PlanarQpParams& params = {});

}  // namespace omniform::safety
