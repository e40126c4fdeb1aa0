#pragma once
// SB_12 B_123, the dilation controller of paper §III-D, eqs. 15–17: R_2 keeps
// separation ρ = l_12 and bearing ψ_12 to R_1; R_3 keeps bearings ψ_13 to R_1
// and ψ_23 to R_2. Changing ρ^d alone contracts or expands the triangle
// without changing its shape (Remark 4): the scale is decoupled.
//
//   ż_3 = G3 ū_3 + F3,  z_3 = (ρ, ψ_12, ψ_13, ψ_23),  ū_3 = (v_2, ω_2, v_3, ω_3)   (eq. 15)
//   G3 = [ cos γ12          d sin γ12         0                 0               ]
//        [ −sin γ12 / l12   d cos γ12 / l12   0                 0               ]
//        [ 0                0                 −sin γ13 / l13    d cos γ13 / l13 ]
//        [ sin ψ23 / l23    −1                −sin γ23 / l23    d cos γ23 / l23 ]
//   F3 = ( −v1 cos ψ12,  v1 sin ψ12 / l12 − ω1,  v1 sin ψ13 / l13 − ω1,  0 )
//   ū_3 = G3⁻¹ (p3 − F3),  p3 = k (z_3^d − z_3) with k1 on ρ, k2 on the bearings  (eq. 16)
//
// G3 is block lower-triangular: rows 1–2 are SB_12C for R_2 (eq. 3); rows
// 3–4, given u_2, are a 2×2 block for R_3. The law solves them in that order
// in closed form — which is G3⁻¹ exactly — and never forms a 4×4 inverse.
//
// Singularity: R_3's block, multiplied by l13 and l23 and with ω_3 scaled by
// d, is [−sin γ13, cos γ13; −sin γ23, cos γ23], |det| = |sin(γ23 − γ13)|: it is
// singular when O_1, O_2 and P_3 are collinear (γ23 − γ13 is the angle at P_3
// between the directions from O_1 and from O_2). kSingular when its condition
// number exceeds SingularityParams::max_condition_number or l13, l23 <
// min_separation; R_2's block as in SB_12C.
//
// Frames and units: relative_state.h; metres, seconds, radians.

#include <optional>

#include "omniform/controllers/controller_types.h"
#include "omniform/controllers/relative_state.h"

namespace omniform::controllers {

/// z_3^d = (ρ^d, ψ_12^d, ψ_13^d, ψ_23^d).
struct DilationTarget {
  double scale = 1.0;      ///< ρ^d = l_12^d [m]
  double bearing12 = 0.0;  ///< ψ_12^d [rad]
  double bearing13 = 0.0;  ///< ψ_13^d [rad]
  double bearing23 = 0.0;  ///< ψ_23^d [rad]
};

/// Eq. 16 for R_2 and R_3 together (the centralized form: R_3 uses R_2's
/// command). `leader_velocity` is R_1's (v_1, ω_1); without it the law is
/// pure feedback in R_1's velocity. Throws std::invalid_argument on bad gains.
TriangleControlOutput DilationControl(const TriangleState& state, const DilationTarget& desired,
                                      const std::optional<VelocityCommand>& leader_velocity,
                                      const ControllerGains& gains, const SingularityParams& singularity = {});

/// Rows 3–4 of eq. 16 for R_3 alone, given R_1's velocity (optional) and R_2's
/// (v_2, ω_2) — an estimate when R_3 runs the law on its own (decentralized),
/// or R_2's command. Throws std::invalid_argument on bad gains.
ControlOutput DilationFollowerControl(const SeparationBearingState& edge13, const SeparationBearingState& edge23,
                                      double desired_bearing13, double desired_bearing23,
                                      const std::optional<VelocityCommand>& leader_velocity,
                                      const VelocityCommand& middle_velocity, const ControllerGains& gains,
                                      const SingularityParams& singularity = {});

}  // namespace omniform::controllers
