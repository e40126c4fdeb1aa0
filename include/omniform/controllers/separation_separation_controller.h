#pragma once
// S_13 S_23 C, the formation shape controller of paper §III-E, eqs. 20–22: R_2
// follows R_1 with SB_12C; R_3 keeps separations l_13^d to R_1 and l_23^d to R_2.
//
//   ż_4 = G4 u_4 + F4,  z_4 = (l12, ψ12, l13, l23),  u_4 = (v2, ω2, v3, ω3)   (eq. 20)
//   G4 = [ cos γ12          d sin γ12         0          0          ]
//        [ −sin γ12 / l12   d cos γ12 / l12   0          0          ]
//        [ 0                0                 cos γ13    d sin γ13  ]
//        [ −cos ψ23         0                 cos γ23    d sin γ23  ]
//   F4 = ( −v1 cos ψ12,  v1 sin ψ12 / l12 − ω1,  −v1 cos ψ13,  0 )
//   u_4 = G4⁻¹ (p4 − F4),  p4 = (k1 e_l12, k2 e_ψ12, k1 e_l13, k1 e_l23)   (eq. 21)
//
// Block lower-triangular like the dilation law: R_2's block is SB_12C, then
// R_3's 2×2 block given u_2, both in closed form (exactly G4⁻¹).
//
// Singularity (§IV-A: "if R_i were collinear, SSC would not be defined"):
// R_3's block with ω_3 scaled by d is [cos γ13, sin γ13; cos γ23, sin γ23],
// |det| = |sin(γ23 − γ13)|, zero when O_1, O_2, P_3 are collinear. kSingular
// when its condition number exceeds SingularityParams::max_condition_number
// or l13, l23 < min_separation; the switching logic then uses an SBC.
//
// A moving target (formation/formation_transition.h): the separations' rates
// are added to their rows of p4, ż = k (z^d − z) + ż^d, so that ė = −k e as
// for the constant z^d of the paper (rates 0).
//
// Frames and units: relative_state.h; metres, seconds, radians.

#include <optional>

#include "omniform/controllers/controller_types.h"
#include "omniform/controllers/relative_state.h"

namespace omniform::controllers {

/// z_4^d = (l_12^d, ψ_12^d, l_13^d, l_23^d).
struct SeparationSeparationTarget {
  double separation12 = 1.0;  ///< l_12^d [m]
  double bearing12 = 0.0;     ///< ψ_12^d [rad]
  double separation13 = 1.0;  ///< l_13^d [m]
  double separation23 = 1.0;  ///< l_23^d [m]
};

/// Eq. 21 for R_2 and R_3 together (centralized: R_3 uses R_2's command).
/// Throws std::invalid_argument on bad gains.
TriangleControlOutput SeparationSeparationControl(const TriangleState& state,
                                                  const SeparationSeparationTarget& desired,
                                                  const std::optional<VelocityCommand>& leader_velocity,
                                                  const ControllerGains& gains,
                                                  const SingularityParams& singularity = {});

/// dl_13^d/dt and dl_23^d/dt [m/s] of a moving target (header comment).
struct SeparationRates {
  double rate13 = 0.0;
  double rate23 = 0.0;
};

/// Rows 3–4 of eq. 21 for R_3 alone, given R_1's velocity (optional) and
/// R_2's (v_2, ω_2) (an estimate, or R_2's command; only v_2 enters), with
/// the desired separations' rates added to their rows.
ControlOutput SeparationSeparationFollowerControl(const SeparationBearingState& edge13,
                                                  const SeparationBearingState& edge23,
                                                  double desired_separation13, double desired_separation23,
                                                  const std::optional<VelocityCommand>& leader_velocity,
                                                  const VelocityCommand& middle_velocity,
                                                  const ControllerGains& gains,
                                                  const SingularityParams& singularity = {},
                                                  const SeparationRates& desired_rates = {});

}  // namespace omniform::controllers
