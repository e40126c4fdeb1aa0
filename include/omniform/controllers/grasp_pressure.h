#pragma once
// The grasp's internal force in distributed manipulation (paper §VI-B.4,
// Fig. 21; DESIGN.md "Controllers"): how hard the trucks that trap a carried
// object press it, beyond what the formation's laws do.
//
// The paper keeps the box "in contact with all three robots" by a
// constraining formation geometry alone. On velocity-driven trucks the
// geometry fixes where the trucks are, not the forces between them and the
// box: a truck's drive pushes with b (v_cmd − v), b = m/τ its drive's
// stiffness (the first-order speed response of the car-like truck), and in
// steady motion the box moves at the team's pace V when the pushes balance
// its floor friction f. With every follower feeding forward its leader's
// command (eqs. 2–3, 15–16) and pressing by k1 e of the laws' steady error
// e, the force on the truck ahead of the box is (2 b k1 e − f) / 3 for one
// truck ahead and two behind — whatever the leader commands. The laws' error
// is whatever the contact geometry leaves, so that force is about zero on a
// shape at the contact (configs/paper_box.yaml) and the contact comes and
// goes; a deeper shape presses harder but pushes the leader faster than its
// g(t), whose open-loop arc then turns too far (ω = κ v).
//
// The grasp pressure makes the internal force F_s explicit, as a speed
// offset of each truck that holds the object, relative to the team's pace:
//   held   (the object behind it, the truck ahead):  −F_s / b
//   pushing (the object ahead of it, behind it):     +n_held F_s / (n_pushing b)
// The offsets sum to zero force on the object: the friction is carried, as
// without them, by the laws; every truck ahead of the object feels F_s more,
// and the leader, held back by exactly what the squeeze pushes it, keeps
// g(t)'s pace. A follower feeds forward its leader's pace — the leader's
// command less the leader's offset (GraspPace; the leader observer measures
// a leader's velocity from its commands so) — not the command, or the
// offsets would cancel through the feed-forward.
//
// A truck holds an object when its bumper's midpoint lies in the object's
// grasp region (the footprint at the start grown by the grasp margin; the
// same region the obstacle detector masks): the front bumper — it pushes the
// object ahead of it; the rear bumper — it is held. The model is along the
// trucks' headings (the team moving forward); a pressure applies only to a
// forward command and keeps the command's curvature (the truck's path),
// changing its speed only.
//
// Units: metres, seconds, radians, newtons. Pure: no I/O.

#include <vector>

#include "omniform/controllers/controller_types.h"

namespace omniform::controllers {

/// How a truck holds a carried object, along its own heading.
enum class GraspSide {
  kNone,     ///< it does not touch the object's grasp region
  kPushing,  ///< the object is ahead of it (its front bumper)
  kHeld,     ///< the object is behind it (its rear bumper): the object pushes it
};

/// A rectangle in the world frame: centre and heading, length along it.
struct Footprint {
  Pose pose;            ///< centre and heading [m, m, rad]
  double length = 0.0;  ///< [m] along the heading
  double width = 0.0;   ///< [m]
};

/// How `truck` holds `object`, whose grasp region is its footprint grown by
/// `grasp_margin` [m] on every side.
GraspSide GraspSideOf(const Footprint& truck, const Footprint& object, double grasp_margin);

/// One carried object's squeeze: F_s [N] and how many trucks hold it from each side.
struct GraspSqueeze {
  double squeeze = 0.0;  ///< [N] F_s ≥ 0
  int pushing = 0;       ///< trucks behind it
  int held = 0;          ///< trucks ahead of it
};

/// The speed offset [m/s] of a truck holding `grasp` from `side`, its drive's
/// stiffness `drive_stiffness` = m/τ [N s/m]: above, 0 for kNone, for a
/// squeeze that no truck can hold on both sides, or a stiffness that is
/// not finite and > 0 (a drive without lag has no speed-to-force law).
double GraspSpeedOffset(GraspSide side, const GraspSqueeze& grasp, double drive_stiffness);

/// The command of a truck that moves at the team's `pace` and presses by
/// `offset`: v = max(0, v_pace + offset) with the pace's curvature
/// (ω = ω_pace v / v_pace); the pace unchanged when it is not forward
/// (v_pace ≤ 0) or the offset is 0.
VelocityCommand WithGraspPressure(const VelocityCommand& pace, double offset);

/// The inverse: the pace of a truck whose command (or its truck model's
/// executed velocity) is `command` and whose offset is `offset`:
/// v = command.v − offset with the command's curvature; the command itself
/// when it is not forward (v ≤ 0), or when the pace would not be (v ≤ offset).
VelocityCommand GraspPace(const VelocityCommand& command, double offset);

}  // namespace omniform::controllers
