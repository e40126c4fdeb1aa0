#pragma once
// The desired values of a follower during a change of formation (§IV's
// switching of shapes, §VI-B.3; docs/DESIGN.md "Hybrid modes"). At the change
// R_j's desired (l_ij^d, ψ_ij^d) of each leader R_i it sees (eqs. 2–3; the
// separations of eqs. 20–21) leave the values measured then, z_0, for the new
// formation's z_T, along one of two references:
//
//  - the polar ramp (formations.transition_s 0, the default): l and ψ linear
//    in one parameter along the path round R_i (ψ the short way), which
//    advances at kPolarRampSpeed; the laws get no rate, so between ticks
//    z^d is a constant of eqs. 3 and 21 as in the paper, and the follower
//    trails the ramp by about its rate over k;
//  - the smooth place transition (transition_s T > 0): the desired place of
//    P_j about R_i (in a frame turned as below) moves along the straight
//    segment from the measured
//    place p_0 = l_0 (cos ψ_0, sin ψ_0) to the new one p_T,
//        p^d(t) = p_0 + s(t / T) (p_T − p_0),  s(τ) = 10τ³ − 15τ⁴ + 6τ⁵,
//    (velocity and acceleration zero at both ends), and the laws get the
//    desired values' rates as feed-forward: eq. 4 with a moving target,
//        ż = k (z^d − z) + ż^d,  so  ė = −k e  with e = z^d − z,
//    the follower on its reference from the measured start (e(0) = 0) on.
//    Where the two shapes put P_j at the same distance behind R_i (the
//    convoy's lattice and in-line shape), the segment is sideways in R_i's
//    frame and no link is asked to fall back along the line; on the polar
//    path it is (round R_i at ψ ≈ 135°, the tangent points backwards), and
//    with every link's leader velocity fed forward each link's fall-back
//    adds to those ahead of it. A segment that passes R_i's centre nearer
//    than kMinSegmentFraction of the smaller of l_0 and l_T (a follower
//    crossing to R_i's other side) takes the polar path instead, with the
//    same profile s and its rates.
//    The shapes' places assume every heading {M}'s (formation_shape.h), but
//    while the places move the robots steer: in the convoy's merge a leader
//    and its follower, from opposite lanes, head off the line by opposite
//    angles, ±30° at T = 5 s. A place fixed in R_i's turning frame swings
//    with its heading (at ψ ≈ 180°, l sin of it along the line: backwards
//    for every link, and the falls add up down a chain as on the polar
//    path). So the segment is taken in the frame halfway between R_i's and
//    R_j's headings, the follower's estimate of {M}'s (its view gives
//    θ_i − θ_j, nothing of R_1's): exact where the two turn alike in
//    opposite senses, half the swing where the leader keeps {M}'s heading
//    (R_2 behind R_1). FromLeaderFrame takes the measured start there,
//    ToLeaderFrame brings the reference back for the law (l is the same in
//    both: the separations of eqs. 20–21 need neither); the rates fed
//    forward are the segment's, not the headings' (θ̇_i − θ̇_j) / 2.
//    While the places move, a follower that H gives two leaders is held on
//    SB_ijC to the nearer (follower_mode_selector.h, places_moving).
// Units: metres, seconds, radians; l, ψ as in formation_shape.h.

#include "omniform/formation/formation_shape.h"

namespace omniform::formation {

/// The desired values in force at an instant of a change and their rates.
struct TransitionReference {
  SeparationBearing desired;
  double separation_rate = 0.0;  ///< dl^d/dt [m/s]
  double bearing_rate = 0.0;     ///< dψ^d/dt [rad/s]
  bool done = false;             ///< desired is the new formation's
};

/// [m/s] speed of P_j^d along the polar ramp: below the §VI leaders'
/// 0.3 m/s, so that a follower falls back behind a moving leader by slowing
/// down, not by reversing.
inline constexpr double kPolarRampSpeed = 0.2;
/// The smooth transition's segment may pass R_i's centre no nearer than
/// this fraction of min(l_0, l_T) (else the polar path).
inline constexpr double kMinSegmentFraction = 0.5;

/// s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ for τ in [0, 1] (clamped outside), and
/// ds/dτ in `rate`.
double QuinticStep(double tau, double* rate);

/// (l, ψ) of a place in R_i's frame re-expressed in the frame halfway
/// between R_i's and R_j's headings, `relative_heading` = θ_i − θ_j
/// (ψ + (θ_i − θ_j) / 2), and back (ψ − (θ_i − θ_j) / 2).
SeparationBearing FromLeaderFrame(const SeparationBearing& place, double relative_heading);
SeparationBearing ToLeaderFrame(const SeparationBearing& place, double relative_heading);

/// The polar ramp from `from` to `to`, `elapsed` ≥ 0 s after the change, at
/// `speed` > 0 m/s along the path (rates 0: the laws get none).
TransitionReference PolarRamp(const SeparationBearing& from, const SeparationBearing& to, double elapsed,
                              double speed);

/// The smooth place transition from `from` to `to` over `duration` s,
/// `elapsed` s after the change; `to` at once for duration ≤ 0 (a step).
TransitionReference SmoothPlaceTransition(const SeparationBearing& from, const SeparationBearing& to,
                                          double elapsed, double duration);

}  // namespace omniform::formation
