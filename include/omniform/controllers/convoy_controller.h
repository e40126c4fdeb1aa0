#pragma once
// Convoy chains of paper §III-B (eqs. 10–11): n robots where R_i follows
// R_{i−1} with SB_{i−1,i}C (eqs. 2–3) for i = 2..n.
//
// Each link is the separation–bearing law of separation_bearing_controller.h.
// In the centralized form computed here, link i takes as its leader's
// velocity the command just computed for R_{i−1} (R_1's from
// `leader_velocity`), which is what R_{i−1} will do, so every link realizes
// ż_{i−1,i} = p exactly. A decentralized robot runs SeparationBearingControl
// with its own estimate of its leader's velocity instead.
//
// String amplification (measured, not in the paper): with a robot aligned
// behind the one ahead (γ = π) the law gives ω_i = −(l/d)(p_ψ + ω_{i−1}) —
// to hold ψ in the leader's rotating frame, P_i must swing l·ω_{i−1} sideways
// and only d·ω_i can swing it. A turn-rate transient therefore grows by ≈ l/d
// per link. With l/d = 2 (d = 0.25 m, 0.5 m spacing) a 10-robot convoy from
// ±0.5 rad errors converges with transient |ω| ≈ 115 rad/s at its tail; with
// the default d = 0.1 m and 0.8 m (l/d = 8) the tail's transient exceeds
// 1e30 rad/s from 1 % errors. On trucks saturation clips this, and then the
// linearization no longer holds (truck_limits.h): long convoys want l/d small
// and small initial errors.
//
// A link whose state is singular (l < min_separation) or invalid gets a zero
// command and that status; the robots behind it then follow a stopped
// leader (which is then exactly true).
//
// Indexing: poses[0] is R_1; links[k] and outputs[k] are robot R_{k+2}
// following R_{k+1}. Units: metres, seconds, radians.

#include <optional>
#include <vector>

#include "omniform/controllers/controller_types.h"
#include "omniform/controllers/relative_state.h"
#include "omniform/controllers/separation_bearing_controller.h"

namespace omniform::controllers {

/// Relative states of the n − 1 links of a convoy from the n world poses;
/// `links` is resized to poses.size() − 1 (empty for fewer than 2 robots).
void ConvoyStatesFromPoses(const std::vector<Pose>& poses, double d, std::vector<SeparationBearingState>& links);

/// SB_{i−1,i}C for every link. `desired` has one target per link, or a single
/// target used for all. `outputs` is resized to links.size(). Throws
/// std::invalid_argument on bad gains or when desired.size() is neither 1
/// nor links.size().
void ConvoyControl(const std::vector<SeparationBearingState>& links,
                   const std::vector<SeparationBearingTarget>& desired,
                   const std::optional<VelocityCommand>& leader_velocity, const ControllerGains& gains,
                   std::vector<ControlOutput>& outputs, const SingularityParams& singularity = {});

/// ConvoyStatesFromPoses followed by ConvoyControl in one pass, with the same
/// results (to rounding): each robot's cos θ, sin θ is computed once and
/// shared by its two links, and cos/sin of ψ and γ come from rotating the unit
/// vector O_{i−1}→P_i, so a link costs one sincos, one atan2 and one sqrt.
/// Fills `links` (for the stability monitor) and `outputs`, both resized to
/// poses.size() − 1. Throws like ConvoyControl.
void ConvoyControlFromPoses(const std::vector<Pose>& poses, const std::vector<SeparationBearingTarget>& desired,
                            const std::optional<VelocityCommand>& leader_velocity, const ControllerGains& gains,
                            std::vector<SeparationBearingState>& links, std::vector<ControlOutput>& outputs,
                            const SingularityParams& singularity = {});

}  // namespace omniform::controllers
