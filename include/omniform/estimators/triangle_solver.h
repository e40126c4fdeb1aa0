#pragma once
// Closed-form relative poses for the team localizer (§V-B, Fig. 9).
//
// SolveTriangle — triangulation of one triple (i, j, k) from the six
// direction vectors û_ab (each in a's frame) and the redundant ranges:
//   1. interior angles ψ_a = ∠(û_ab, û_ac) = atan2(|û_ab × û_ac|, û_ab·û_ac)
//      (the paper's cos⁻¹(û·û), better conditioned near 0 and π); their sum
//      should be π, the excess 3δ is removed in equal thirds (least squares);
//   2. sine rule: the side opposite vertex a has length s·sin(ψ_a − δ) — the
//      shape to one unknown scale s (sin(ψ_a − δ) from the sin ψ_a, cos ψ_a of
//      step 1 and one sin δ, cos δ);
//   3. scale from the ranges (two per robot, up to six): weighted least
//      squares s = Σ w r d / Σ w d², w = 1/σ_r², d the unit-scale side;
//   4. translations ^aT_b = s d_ab û_ab; rotation ^aR_b from the two pairs of
//      eq. 34, −^aT_b = ^aR_b ^bT_a and ^aT_c − ^aT_b = ^aR_b ^bT_c, as unit
//      directions (û_ba ↦ −û_ab, û_bc ↦ unit(^aT_c − ^aT_b)) solved in closed
//      form by RotationFromUnitVectorPairs (eq. 36; eq. 37 is singular here,
//      see there).
// Each û is normalized once, in SolveTriangle.
// It is a full 3-D solution (non-level robots too).
//
// SolvePair — pair-wise localization in the plane (robots on a flat floor):
// with planar bearings β_ab of b seen by a and β_ba of a seen by b,
//   ^aT_b = r (cos β_ab, sin β_ab, 0),  θ_b − θ_a = β_ab + π − β_ba,
// r the inverse-variance mean of the two ranges (one suffices). Bearings are
// taken from the directions' x, y components.
//
// Degenerate input (not seen, zero or NaN vectors, no range, an angle sum
// far from π, coincident robots) gives a status, never an exception or NaN.
// Units: metres, radians.

#include <Eigen/Core>

#include "omniform/estimators/team_observations.h"

namespace omniform::estimators {

enum class RelativePoseStatus {
  kOk,
  kNotVisible,    ///< a direction needed is not seen
  kInvalidInput,  ///< zero or non-finite direction, no usable range
  kDegenerate,    ///< collinear/coincident robots, inconsistent angles, rotation undetermined
};

/// Pose of robot b in robot a's frame: p_a-frame = rotation · p_b-frame + translation.
struct RelativePose {
  RelativePoseStatus status = RelativePoseStatus::kNotVisible;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();     ///< ^aR_b
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();      ///< ^aT_b, m
  double position_sigma = 0;  ///< m, approximate 1σ of the translation
  double heading_sigma = 0;   ///< rad, approximate 1σ of the rotation about z
};

struct TriangleParams {
  double max_angle_sum_error = 0.35;  ///< rad (20°): |Σψ − π| above this is inconsistent input
  double max_rotation_residual = 0.2;  ///< rms of the eq. 36 fit on unit vectors above this: inconsistent
};

struct TriangleSolution {
  RelativePoseStatus status = RelativePoseStatus::kNotVisible;
  int robots[3] = {0, 0, 0};            ///< team indices of vertices 0, 1, 2
  double interior_angle[3] = {0, 0, 0};  ///< ψ at each vertex after the sum correction, rad
  double min_interior_angle = 0;        ///< rad, the conditioning figure for mode switching
  double angle_sum_error = 0;           ///< Σψ − π before correction, rad
  double scale = 0;                     ///< m per unit (unit sides are sin ψ)
  double scale_sigma = 0;               ///< m per unit, 1σ from the ranges
  double side[3] = {0, 0, 0};           ///< metric side opposite vertex v, m
  double bearing_sigma = 0;             ///< rad, largest direction σ of the six
  Eigen::Vector3d unit[3][3];           ///< û between vertices (unit[a][b] in a's frame; diagonal unused)
};

/// Steps 1–3 for robots (i, j, k) of the team (any order, all different).
TriangleSolution SolveTriangle(const TeamObservations& observations, int i, int j, int k,
                               const TriangleParams& params = {});

/// Step 4: pose of vertex b in vertex a's frame (a, b ∈ {0, 1, 2}, a ≠ b).
RelativePose TriangleEdgePose(const TriangleSolution& triangle, int a, int b, const TriangleParams& params = {});

/// Pair-wise pose of robot b in robot a's frame (header comment).
RelativePose SolvePair(const TeamObservations& observations, int a, int b);

}  // namespace omniform::estimators
