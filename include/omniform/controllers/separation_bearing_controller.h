#pragma once
// SB_ijC, the separation–bearing (basic leader-following) controller of paper
// §III-B, eqs. 2–4: follower R_j keeps separation l_ij^d and bearing ψ_ij^d
// to leader R_i.
//
//   ż_j = G1(z_j) u_j + F1(z_j, u_i),   z_j = (l_ij, ψ_ij),  u = (v, ω)   (eq. 2)
//   G1 = [ cos γ_ij        d sin γ_ij      ]    F1 = [ −v_i cos ψ_ij          ]
//        [ −sin γ_ij / l   d cos γ_ij / l  ]         [ v_i sin ψ_ij / l − ω_i ]
//   u_j = G1⁻¹ (p1 − F1),   p1 = (k1 (l^d − l), k2 (ψ^d − ψ))                (eq. 3)
// so that ż_j = p1 (eq. 4). G1⁻¹ is used in its closed form
//   G1⁻¹ = [ cos γ        −l sin γ     ]
//          [ sin γ / d    l cos γ / d  ],  det G1 = d / l,
// which never needs a numerical inverse. The bearing error ψ^d − ψ is wrapped
// into (-π, π] so that the follower turns the short way.
//
// Rejoin (gains.rejoin_fraction s > 0; the paper's gains are constants and it
// is silent on large errors): the bearing's auxiliary input is
//   p_ψ = w k2 (ψ^d − ψ),   w = min(1, (s l^d / |l^d − l|)²),
// the paper's law wherever the separation error is within s of l^d. Far from
// its place — a follower released from a restraint 1.5 m beyond its 0.6 m and
// 110° round its leader's circle (Fig. 17) — the tangential term
// k2 l (ψ^d − ψ) outweighs the radial one; the truck, clipped to its speed and
// curvature, then circles its leader instead of closing in. With w the radial
// term leads until the separation is near, and the bearing follows: V =
// ½ (e_l² + e_ψ²) still falls along eq. 4's flow, V̇ = −k1 e_l² − w k2 e_ψ²
// with w > 0, so Theorem 1's argument is unchanged; only the rate of ψ.
// Separation first also means closing at full speed, and eq. 4's
// exponential approach, ż = −k1 e_l, brakes later than a truck limited to
// a_max and lagging τ can: from 1 m/s, released 2 m out, the follower ran
// 0.1 m into its 0.6 m on a correct estimate. So the closing rate is held
// to what the truck can still stop from inside the distance left
// (gains.closing_deceleration a > 0, gains.closing_delay τ'):
//   p_l ≥ −c(l − l^d),   c(D) = a (√(τ'² + 2D/a) − τ'),
// the speed from which, after τ' at that speed, braking at a stops in D
// (c²/2a + τ' c = D). It bounds p_l only while l > l^d and only above
// eq. 4's rate (k1 e_l > −c: at k1 = 2, a = 1 m/s², τ' = 0.175 s for e_l
// above ≈ 0.33 m), so near the formation the law is eq. 3 unchanged, and
// V̇ = −k1 e_l² is replaced by −|p_l e_l| < 0 where it binds: still
// decreasing.
//
// A moving target (a change of formation, formation/formation_transition.h):
// with the desired values' rates ż^d the auxiliary input is p1 + ż^d, so that
// ż_j = k (z^d − z) + ż^d and the error still obeys ė = −k e (eq. 4 for
// e = z^d − z); the rates are 0 for the paper's constant z^d.
//
// Feed-forward (§VI-B.2 compares both): with an estimate of the leader's
// velocity u_i the law cancels F1 exactly; without one (std::nullopt) it is
// pure feedback, u_j = G1⁻¹ p1, and ż_j = p1 + F1 — the steady lag the paper
// reports in Figs. 14–15.
//
// Singularity: G1 is invertible for every l > 0 (det = d / l), but ψ is
// undefined at l = 0 and F1 grows as 1/l, so the law returns kSingular when
// l < SingularityParams::min_separation. The normalized block (rows at unit
// norm, ω column divided by d) is a rotation: condition_number is 1.
//
// Frames and units: relative_state.h (l from the leader's centre to the
// follower's reference point, ψ in the leader's frame); metres, seconds, radians.

#include <optional>

#include "omniform/controllers/controller_types.h"
#include "omniform/controllers/relative_state.h"

namespace omniform::controllers {

/// z_j^d = (l_ij^d, ψ_ij^d).
struct SeparationBearingTarget {
  double separation = 1.0;  ///< l_ij^d [m], > 0
  double bearing = 3.14159265358979323846;  ///< ψ_ij^d [rad]; π = straight behind the leader
  double separation_rate = 0.0;  ///< dl_ij^d/dt [m/s] (a moving target; header comment)
  double bearing_rate = 0.0;     ///< dψ_ij^d/dt [rad/s]
};

/// w of the rejoin (above): min(1, (s l^d / |l^d − l|)²); 1 when s is 0.
double RejoinBearingWeight(double separation, double desired_separation, double rejoin_fraction);

/// c(D) of the rejoin's braking bound (above): the closing speed [m/s] from
/// which a truck braking at `deceleration` after `delay` stops within
/// `distance` ≥ 0 m; 0 for distance ≤ 0.
double ClosingSpeedBound(double distance, double deceleration, double delay);

/// Eq. 3: the follower's (v_j, ω_j), with the rejoin weight on k2 and its
/// braking bound on p_l (gains.closing_deceleration > 0), and the target's
/// rates added to p1. Throws
/// std::invalid_argument on bad gains (ValidateGains); k1, k2, d,
/// rejoin_fraction, closing_deceleration and closing_delay are used.
ControlOutput SeparationBearingControl(const SeparationBearingState& state,
                                       const SeparationBearingTarget& desired,
                                       const std::optional<VelocityCommand>& leader_velocity,
                                       const ControllerGains& gains,
                                       const SingularityParams& singularity = {});

/// u_j = G1⁻¹ (p − F1) for a given auxiliary input p = (p_l, p_ψ) and leader
/// velocity (zero for pure feedback); no checks. The block the dilation and
/// SSC laws share for R_2 and the convoy for every link.
VelocityCommand SolveSeparationBearing(const SeparationBearingState& state, double p_separation,
                                       double p_bearing, const VelocityCommand& leader_velocity, double d);

}  // namespace omniform::controllers
