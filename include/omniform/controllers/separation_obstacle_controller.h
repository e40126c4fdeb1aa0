#pragma once
// SD_oC, the leader–obstacle controller of paper §III-C, eqs. 12–14: follower
// R_j keeps separation l_ij^d to leader R_i and distance δ_o from its
// reference point P_j to the nearest obstacle point O.
//
// The virtual robot R_o moves on the obstacle's boundary at O with heading
// θ_o along the boundary (relative_state.h: P_j on its right, n = (P_j − O)/δ
// = (sin θ_o, −cos θ_o)). With γ_oj = θ_o − θ_j:
//   ż_j = G2 u_j + F2,   z_j = (l_ij, δ)                                (eq. 12)
//   G2 = [ cos γ_ij   d sin γ_ij  ]     F2 = [ −v_i cos ψ_ij ]
//        [ sin γ_oj   −d cos γ_oj ]          [ 0             ]
//   u_j = G2⁻¹ (p2 − F2),  p2 = (k1 (l^d − l), ko (δ_o − δ))            (eq. 13)
// and ż_j = p2 (eq. 14). F2's zero is exact for a static obstacle: δ is the
// distance to the obstacle's boundary, whose gradient at P_j is n for any
// smooth boundary (a wall, a disc, a convex polygon away from its corners).
//
// Note on the sign: the paper prints +d cos γ_oj in G2. Differentiating δ
// along eq. 1 gives −d cos γ_oj with the frame above (and no choice of θ_o
// gives the printed row); the derived row is also the one whose determinant,
// −d cos(γ_oj − γ_ij), is the condition of Remark 2. We use the derived row;
// the test checks ż = p2 by finite differences of δ.
//
// Singularity (Remark 2): G2 is singular when cos(γ_oj − γ_ij) = 0, i.e. the
// leader direction O_i→P_j and the obstacle normal O→P_j are collinear. The
// normalized block [cos γ_ij, sin γ_ij; sin γ_oj, −cos γ_oj] has
// |det| = |cos(γ_oj − γ_ij)|; the law returns kSingular when its condition
// number exceeds SingularityParams::max_condition_number, or when l or δ is
// below min_separation.
//
// Units: metres, seconds, radians.

#include <optional>

#include "omniform/controllers/controller_types.h"
#include "omniform/controllers/relative_state.h"

namespace omniform::controllers {

/// z_j^d = (l_ij^d, δ_o).
struct SeparationObstacleTarget {
  double separation = 1.0;         ///< l_ij^d [m]
  double obstacle_distance = 0.5;  ///< δ_o [m], desired distance of P_j to the obstacle
};

/// Eq. 13. Uses k1, ko and d of `gains` (throws std::invalid_argument on bad
/// gains). Without a leader velocity estimate the law is pure feedback (F2 = 0).
ControlOutput SeparationObstacleControl(const SeparationBearingState& leader_state,
                                        const ObstacleState& obstacle,
                                        const SeparationObstacleTarget& desired,
                                        const std::optional<VelocityCommand>& leader_velocity,
                                        const ControllerGains& gains,
                                        const SingularityParams& singularity = {});

}  // namespace omniform::controllers
