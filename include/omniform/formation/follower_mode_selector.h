#pragma once
// FollowerModeSelector: the switching strategy S_w of §IV-A for one follower
// R_j, generalized from the paper's three robots to n by visibility and range.
//
// In priority order, from what R_j itself measures:
//  1. the collision detector's flag rose (a contact begins: the flag was
//     clear at the previous decision)              → CollisionRecovery;
//     a flag that stays set does not propose it again: the recovery is a
//     bounded manoeuvre (collision_recovery.h), after which the robot goes
//     back to its leaders whatever the flag says, and only a new contact
//     (the flag clearing, then rising) starts another. (The paper gives the
//     mode, not its exit; a level-triggered recovery never ends while a
//     detector keeps seeing the contact — or a teammate it mistook for one.)
//  2. no leader i < j visible within r2           → AutonNavig
//     (paper: (l13 > r2) & (l23 > r2), (l12 > r2) & (δ > δ_safe));
//  3. an obstacle nearer than δ_safe on the side β_io < π of the leader
//     line, not behind the robot, the leader within r2 → SD_ioC
//     (paper, Fig. 7: (δ < δ_safe) & (β1o < π) & (l12 < r2)); once in it,
//     it stays until δ > δ_safe or the robot has passed the obstacle (its
//     direction more than kObstacleBehindAngle off the heading: SD_oC's
//     virtual robot would then pull it backwards to keep δ_o from a point
//     it has left behind — the paper's obstacles are passed, not orbited);
//     not entered, though, by a follower in its leader's wake (its desired
//     place straight behind the leader, within the leader's half-width of
//     its path: the in-line convoy of §VI-B.3, whose followers "negotiate
//     the obstacles while following the leader") for an obstacle that is
//     not on its way to the leader — behind it along the line of sight to
//     the leader, or beside that line by more than the wake's half-width
//     (kWakeWidthFactor body half-widths): the leader passed there and
//     SB_ijC, which retraces the leader's path, clears it as the leader
//     did. (Without this, the walls of a passage narrower than 2 δ_o, which
//     a convoy goes through, would put its followers into SD_oC, whose δ_o
//     there cannot be held; and the wall's end, abreast-behind once passed,
//     would bring it back as the follower turns after its leader.)
//  4. H asks for a two-leader controller (SSC or dilation) and both leaders
//     are within r1, not collinear (the triangle inequality holds) and in
//     their places with respect to each other (below)
//                                                → that controller
//     (paper, Fig. 6: (l13 < r1) & (l23 < r1) → S13S23C);
//     — but not while a smooth change of formation moves R_j's places
//     (FollowerObservation::places_moving);
//  5. otherwise SB_ijC with H's leader if it is within r2, else with the
//     nearest leader within r2 (paper: (l13 < l23) & (l23 > r1) & (l13 < r2)
//     → SB13C, and symmetrically SB23C).
// Leaders in place (the paper is silent; Theorems 2 and 3 assume the
// leaders move together, their relative velocity and orientation bounded by
// small numbers): the two-leader laws hold R_j's place with respect to both
// leaders, so their equilibrium (Fig. 6, right: the point l13^d from R_1 and
// l23^d from R_2) is R_j's place in the formation only while the leaders
// stand at theirs. A second leader held back (Fig. 17's restraint) drags
// R_j: as l12 grows towards l13^d + l23^d the equilibrium slides onto the
// segment between the leaders (the triangle inequality of §IV-A fails), the
// line along which the released R_2 drives back to R_1. So the two-leader
// controller is taken only while the distance between the leaders' centres,
// from R_j's two estimates, is within kLeaderPlaceTolerance of the
// formation's (FollowerObservation::leaders_distance_desired), and left
// `hysteresis` beyond that; out of place, R_j follows one leader by rule 5
// until they are back. That distance is the only way the
// leaders enter the SSC equilibrium; at equilibrium headings it is the
// shape's, and a follower turned Δθ off its leader's heading moves it by at
// most 2 d sin(Δθ/2) (2.6 cm at 15°, d = 0.1 m). The rule needs the laws to
// hold the shape while moving, i.e. the leaders' velocities fed forward:
// under pure feedback (§VI-B.2) the formation trails its shape by about
// v1/k1 (25-30 % on the paper's triangles), and the caller leaves the
// distance NaN (rule off).
// Every boundary (r1, r2, δ_safe) is a Schmitt trigger entered at the
// boundary and left `hysteresis` beyond it, and collinearity a trigger on the
// angle between the two leaders' bearings, so that measurement noise cannot
// make the choice chatter. The dwell time of a mode is the controller
// automaton's business (hybrid/hybrid_automaton.h), not this class's.
// Units: metres, radians (bearings in R_j's body frame).

#include <limits>
#include <map>
#include <string>
#include <vector>

#include "omniform/config/formation_config.h"
#include "omniform/formation/controller_choice.h"
#include "omniform/hybrid/hysteresis.h"

namespace omniform::formation {

/// What R_j knows of one possible leader i < j this step.
struct LeaderObservation {
  int robot = 0;
  bool visible = false;     ///< detected (or estimated) this step
  double separation = 0.0;  ///< l_ij [m]
  double bearing = 0.0;     ///< direction of R_i in R_j's body frame [rad]
  /// The formation's desired (l_ij, ψ_ij) of this pair (formation_shape.h),
  /// for the wake rule; NaN: not known (no wake rule for this leader).
  double desired_separation = std::numeric_limits<double>::quiet_NaN();
  double desired_bearing = std::numeric_limits<double>::quiet_NaN();
};

/// The obstacle and collision detectors' output for R_j (obstacle_t).
struct ObstacleObservation {
  bool valid = false;      ///< an obstacle point was found
  double distance = 0.0;   ///< δ [m]
  double direction = 0.0;  ///< direction of the nearest point in R_j's body frame [rad]
  bool collision = false;
};

struct FollowerObservation {
  std::vector<LeaderObservation> leaders;  ///< robots i < j; absent = not seen
  ObstacleObservation obstacle;
  /// [m] the formation's distance between the centres of the two leaders of
  /// H's two-leader controller (`preferred` of Decide), for the
  /// leaders-in-place rule (header comment); NaN: not known, or the laws
  /// run without the leaders' velocities (no such rule).
  double leaders_distance_desired = std::numeric_limits<double>::quiet_NaN();
  /// [rad] body-frame bearing of the point the safety filter has held this
  /// robot short of for its hold time (safety/safety_hold.h), on the step
  /// that hold is named; NaN otherwise. Answered like a collision: the
  /// recovery manoeuvre away from it.
  double safety_hold_bearing = std::numeric_limits<double>::quiet_NaN();
  /// A smooth change of formation (formations.transition_s > 0) is moving
  /// R_j's places (formation_transition.h): the two-leader controller of
  /// rule 4 waits for its end, and R_j follows the nearer of H's leaders
  /// with SB_ijC (rule 5). Leaving an in-line convoy, R_j starts collinear
  /// with its two leaders, where S_ik S_jk C is singular (Remark 2), and
  /// taken as soon as the triangle was no longer thin it multiplied the
  /// estimates' noise by its condition number (docs/DESIGN.md "Hybrid modes").
  bool places_moving = false;
};

struct ModeDecision {
  ControllerChoice choice;
  std::string guard;  ///< the rule that decided, e.g. "l13 < r1 and l23 < r1"
};

class FollowerModeSelector {
 public:
  /// Smallest angle between two leaders' bearings (other than 0 or π) for
  /// which a two-leader controller is used: the paper's 10° of §V-B, below
  /// which the triangle is too thin for SSC (Remark 2).
  static constexpr double kCollinearAngle = 10.0 * 3.14159265358979323846 / 180.0;
  /// An obstacle whose direction is more than this off the heading is behind
  /// the robot: SD_oC is not entered for it (entered only below
  /// kObstacleAheadAngle, the band between is the hysteresis).
  static constexpr double kObstacleBehindAngle = 120.0 * 3.14159265358979323846 / 180.0;
  static constexpr double kObstacleAheadAngle = 100.0 * 3.14159265358979323846 / 180.0;

  /// The leaders of a two-leader controller are in place while the distance
  /// between their centres is within this fraction of the formation's. It
  /// tells a leader that does not move with the formation (held back: on the
  /// paper's triangle 130 % off within the 5 s restraint, degenerate at
  /// l13^d + l23^d = 1.91 l12^d) from a chain's tracking errors, which in a
  /// wedge of followers of followers reach tens of percent: at the report's
  /// 10 % the rule took scale_wedge30's followers off their S S C laws
  /// (formation held, median 0.84 → 0.67, and obstacle contacts); at 50 %
  /// it does not (0.84), and the restrained truck of the switching run is
  /// still caught (0 contacts over 20 seeds).
  static constexpr double kLeaderPlaceTolerance = 0.50;

  /// The wake's half-width in body half-widths: the body's own, plus as much
  /// again for the leader-following error.
  static constexpr double kWakeWidthFactor = 2.0;

  /// `body_half_width` [m]: half the truck's width, for the wake rule (rule
  /// 3); 0 turns that rule off (SD_oC for every obstacle as Fig. 7 has it).
  FollowerModeSelector(int follower, const config::SwitchingParams& params, double body_half_width = 0.0);

  /// The mode for this step. `preferred` is what H asks of R_j
  /// (ChoiceFromEdges of its incoming edges).
  ModeDecision Decide(const FollowerObservation& observation, const ControllerChoice& preferred);

  const ModeDecision& last() const { return last_; }

 private:
  struct LeaderTriggers {
    hybrid::Hysteresis within_r1;
    hybrid::Hysteresis within_r2;
  };
  LeaderTriggers& TriggersFor(int leader);
  ControllerChoice Single(FollowerMode mode, int leader) const;

  int follower_;
  config::SwitchingParams params_;
  double margin_;
  double body_half_width_;
  std::map<int, LeaderTriggers> triggers_;
  hybrid::Hysteresis obstacle_near_;
  hybrid::Hysteresis thin_triangle_;  // on: the two leaders are (nearly) collinear seen from R_j
  hybrid::Hysteresis obstacle_ahead_; // on: |direction| below kObstacleAheadAngle, off above kObstacleBehindAngle
  bool collision_flag_ = false;       // the detector's flag at the previous decision
  // The two-leader controller's leaders out of place (header comment): a
  // Schmitt trigger by hand, since its threshold scales with the desired
  // distance, which a formation change may change.
  bool leaders_apart_ = false;
  ModeDecision last_;
};

/// β_io of Fig. 7: the angle from the vector l_ij (leader → follower) to the
/// vector δ (follower → nearest obstacle point), in [0, 2π).
double ObstacleLeaderAngle(double leader_bearing, double obstacle_direction);

/// The wake rule of FollowerModeSelector (rule 3): true when R_j's desired
/// place (l^d, ψ^d) is in its leader's wake (behind it, less than
/// `body_half_width` off its axis) and the obstacle point (δ, direction) is
/// not on its way to the leader seen at `leader_bearing` — not ahead along
/// that line of sight within kWakeWidthFactor · body_half_width of it. False
/// whenever a value is unknown or `body_half_width` is not > 0.
bool WakeClearsObstacle(double desired_separation, double desired_bearing, double leader_bearing,
                        double obstacle_distance, double obstacle_direction, double body_half_width);

}  // namespace omniform::formation
