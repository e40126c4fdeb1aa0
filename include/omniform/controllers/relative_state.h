#pragma once
// Relative states the control laws of paper §III take as input, and the
// functions that compute them from world poses (simulator truth, tests) or
// from what a follower measures in its own frame (the estimators' output).
//
// Geometry (paper Fig. 2). Robot R_j's reference point is P_j = O_j + d·(cos θ_j,
// sin θ_j), d ahead of its centre O_j on its heading. For a leader R_i and a
// follower R_j:
//   l_ij  = |P_j − O_i|                  separation, from the LEADER'S CENTRE
//                                        to the FOLLOWER'S REFERENCE POINT;
//   ψ_ij  = angle of (P_j − O_i) measured in the LEADER'S body frame
//           (ψ = π: the follower's point is straight behind the leader);
//   γ_ij  = θ_i + ψ_ij − θ_j             (eq. 2).
// With these definitions ż = G1 u_j + F1 of eq. 2 holds exactly.
//
// Units: metres and radians; angles are wrapped into (-π, π].

#include "omniform/controllers/controller_types.h"

namespace omniform::controllers {

/// Follower R_j relative to leader R_i (SB_ijC, eqs. 2–3).
struct SeparationBearingState {
  double separation = 1.0;        ///< l_ij [m], > 0
  double bearing = 0.0;           ///< ψ_ij [rad], leader's frame
  double relative_heading = 0.0;  ///< θ_i − θ_j [rad]
  /// γ_ij = θ_i + ψ_ij − θ_j [rad], wrapped.
  double Gamma() const { return WrapAngle(bearing + relative_heading); }
};

/// (l_ij, ψ_ij, θ_i − θ_j) of `follower` behind `leader`, both world poses.
SeparationBearingState SeparationBearingFromPoses(const Pose& leader, const Pose& follower, double d);

/// The follower's pose that has relative state `state` to `leader` (the
/// inverse of SeparationBearingFromPoses); used to place robots in a shape.
Pose FollowerPoseFromSeparationBearing(const Pose& leader, const SeparationBearingState& state, double d);

/// (l_ij, ψ_ij, θ_i − θ_j) from the follower's own view of its leader: the
/// leader's centre at `range` [m] and `leader_bearing` [rad] in the follower's
/// body frame, measured from the follower's centre O_j, and the relative
/// heading θ_i − θ_j (what the EKF of §V-A estimates as ρ, β, θ_i − θ_j).
SeparationBearingState SeparationBearingFromFollowerView(double range, double leader_bearing,
                                                         double relative_heading, double d);

/// The follower's reference point relative to the nearest obstacle point O
/// (SD_oC, eqs. 12–13). The virtual robot R_o sits at O on the obstacle's
/// boundary with heading θ_o along the boundary, oriented so that P_j lies on
/// its right: the unit vector n = (P_j − O)/δ is (sin θ_o, −cos θ_o).
struct ObstacleState {
  double distance = 1.0;          ///< δ = |P_j − O| [m]
  double relative_heading = 0.0;  ///< γ_oj = θ_o − θ_j [rad]
};

/// From the nearest obstacle point (x forward, y left) in the follower's body
/// frame, measured from its centre O_j (obstacle_t's nearest_x/nearest_y).
/// A point exactly at P_j gives distance 0 and relative_heading π/2.
ObstacleState ObstacleStateFromBodyPoint(double x, double y, double d);

/// From the nearest obstacle point (ox, oy) in the world frame.
ObstacleState ObstacleStateFromWorldPoint(const Pose& follower, double ox, double oy, double d);

/// The three edges of a three-robot formation (paper Fig. 4): R_2 behind
/// R_1, R_3 behind R_1 and behind R_2 — each with the follower's reference
/// point (edge 2→3 uses O_2 and P_3).
struct TriangleState {
  SeparationBearingState edge12;
  SeparationBearingState edge13;
  SeparationBearingState edge23;
};

TriangleState TriangleStateFromPoses(const Pose& r1, const Pose& r2, const Pose& r3, double d);

}  // namespace omniform::controllers
