#pragma once
// The stability monitor of paper §III–IV: Lyapunov functions computed from
// the relative state, published with the mode (DESIGN.md, "Hybrid modes").
//
//   eq. 8:  V = e12ᵀ P12 e12 + ½ e3²,  e = (l^d − l, ψ^d − ψ, θ_i − θ_j)   (eq. 5)
//   eq. 10: V_1…n = Σ_{i=2..n} e_{i−1,i}ᵀ P e_{i−1,i} + ½ e_θi²,
//           e_θi = θ_{i−1} − θ_i (the paper writes ψ^d = π for a convoy;
//           here ψ^d is each link's target)
//   eq. 23: V = V3 + V12, V3 = ½ (e1² + e4² + e3²), V12 = ½ (e7² + e8² + e9²)
//           e1 = l13^d − l13, e4 = l23^d − l23, e3 = θ1 − θ3,
//           e7 = l12^d − l12, e8 = ψ12^d − ψ12, e9 = θ1 − θ2.
// Angle errors are wrapped into (-π, π]. Pure functions; units m and rad
// (V mixes them as the paper does).

#include <vector>

#include "omniform/controllers/relative_state.h"
#include "omniform/controllers/separation_bearing_controller.h"
#include "omniform/controllers/separation_separation_controller.h"

namespace omniform::controllers {

/// The symmetric positive definite P12 of eq. 8, [[p11, p12], [p12, p22]].
/// The default ½ I makes eq. 8 the V12 of eq. 23.
struct LyapunovWeight {
  double p11 = 0.5;
  double p12 = 0.0;
  double p22 = 0.5;
};

/// Eq. 8 for one leader–follower pair. Throws std::invalid_argument when
/// `weight` is not positive definite.
double LeaderFollowerLyapunov(const SeparationBearingState& state, const SeparationBearingTarget& desired,
                              const LyapunovWeight& weight = {});

/// Eq. 10 for a convoy (links as in convoy_controller.h; one target per link
/// or one for all). Throws std::invalid_argument on a bad weight or target count.
double ConvoyLyapunov(const std::vector<SeparationBearingState>& links,
                      const std::vector<SeparationBearingTarget>& desired, const LyapunovWeight& weight = {});

/// Eq. 23's two parts for a three-robot formation with its desired
/// separations (l12^d, ψ12^d, l13^d, l23^d — the SSC target, or the one the
/// formation gives every mode q1–q3).
struct TriangleLyapunov {
  double v3 = 0.0;   ///< ½ (e1² + e4² + e3²): the function that decides the switched system's stability
  double v12 = 0.0;  ///< ½ (e7² + e8² + e9²): SB_12C, common to every mode
  double Total() const { return v3 + v12; }
};
TriangleLyapunov FormationLyapunov(const TriangleState& state, const SeparationSeparationTarget& desired);

}  // namespace omniform::controllers
