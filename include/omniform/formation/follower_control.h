#pragma once
// FollowerControl: the pure core of a follower's HybridController agent
// (DESIGN.md "Hybrid modes", paper Fig. 1, §III–IV). One Step per control
// period (ΔT = 50 ms):
//  1. the switching strategy (FollowerModeSelector, Figs. 6–7) proposes a
//     controller from what the robot's estimators say of its leaders and
//     its obstacle detector says of the nearest obstacle (and, for H's
//     two-leader controller with the leaders' velocities fed forward, the
//     formation's distance between those leaders: the selector's
//     leaders-in-place rule);
//  2. a hybrid automaton (hybrid/hybrid_automaton.h) decides whether to
//     take it: main modes "formation" (submodes SBC, SSC, DILATION, each with
//     the dwell time switching.dwell_s), "SDoC", "AutonNavig" and
//     "CollisionRecovery"; leaving formation keeping for a safety mode is
//     declared on the composite mode, so no submode's dwell delays it; a
//     collision recovery runs its whole manoeuvre; every transition is
//     recorded with the guard that fired and the Lyapunov value;
//  3. the active mode's law gives (v, ω) — SB_ijC (eqs. 2–3) with the
//     leader's estimated velocity as feed-forward (none with
//     gains.feed_forward false, nor for a view without a velocity: the
//     team localizer's, §V-B; v_i only with gains.feed_forward_turn_rate
//     false), S_ij S_kj C (eqs. 20–21,
//     R_j's rows), the dilation bearings (eqs. 15–16, R_j's rows), SD_oC
//     (eqs. 12–13), autonomous navigation, or collision recovery (away
//     from the contact latched at entry, then turn; bounded); a singular
//     law (Remark 2) gives a stop and the status, and the selector's next
//     decision leaves the mode;
//     autonomous navigation re-acquires: it pursues (target_pursuit.h, with
//     obstacle avoidance) the leader H names, or the nearest, where its
//     estimate puts it — a leader beyond r2 is still tracked — and, once no
//     estimate is usable, where it was last estimated, dead-reckoned with
//     the leader's estimated (v, ω) and the follower's own commands, for at
//     most kGoalLifetime; it stops only without any such goal. The standoff
//     is that leader's desired separation, so the pursuit ends inside r2,
//     where the switching strategy takes the robot back into formation;
//  4. the command is saturated to the truck's limits (explicit, reported).
// Desired values come from the active FormationShape: its edge targets, and
// for a pair that is not an edge of H (a fallback such as SB13C when H asks
// for S13S23C) the shape's own (l, ψ), which is eq. 24's choice of ψ13^d.
// A formation change (SetFormation) does not step them: for each leader seen
// at the change, the desired (l, ψ) move from the measured ones to the new
// formation's (formation_transition.h): with formations.transition_s 0 along
// the polar path in the leader's frame (ψ the short way round) at
// kPolarRampSpeed, so that the law is never asked for a 90° bearing error at
// once (from beside R_2 to behind it, ψ23 from −90° to 180°, that step gave
// SB23C (eqs. 2–3) k2·l·π/2 ≈ 1.6 m/s of tangential velocity behind a leader
// at 0.3 m/s: full reverse at full lock, a loop where Fig. 19 has a smooth
// merge); with transition_s T > 0 the place moves along the straight segment
// to the new place over T (in the frame halfway between the leader's heading
// and the follower's), and SBC and SSC get the desired values' rates as
// feed-forward (the dilation's bearings and SDoC do not).
// Units: metres, seconds, radians; leader views in the follower's body frame.

#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "omniform/config/scenario_config.h"
#include "omniform/controllers/collision_recovery.h"
#include "omniform/controllers/controller_types.h"
#include "omniform/controllers/truck_limits.h"
#include "omniform/formation/follower_mode_selector.h"
#include "omniform/formation/formation_shape.h"
#include "omniform/formation/formation_transition.h"
#include "omniform/formation/pass_clearance.h"
#include "omniform/hybrid/transition_log.h"

namespace omniform::formation {

/// What R_j's observer of leader i estimates (leader_estimate_t).
struct LeaderView {
  int leader = 0;
  bool usable = false;        ///< tracking, or predicting for less than the stale age
  double range = 0.0;         ///< ρ [m], leader's centre from R_j's centre
  double bearing = 0.0;       ///< β [rad], in R_j's body frame
  double relative_heading = 0.0;  ///< θ_i − θ_j [rad]
  double v = 0.0;             ///< leader's v [m/s]
  double omega = 0.0;         ///< leader's ω [rad/s]
  bool velocity_valid = false;
};

struct FollowerInputs {
  double time_s = 0.0;
  std::vector<LeaderView> leaders;
  ObstacleObservation obstacle;
  /// [rad] FollowerObservation::safety_hold_bearing: the safety filter's
  /// deadlock named on this step (safety/safety_hold.h), else NaN.
  double safety_hold_bearing = std::numeric_limits<double>::quiet_NaN();
};

struct FollowerStep {
  controllers::VelocityCommand command;       ///< saturated
  controllers::SaturationReport saturation;
  controllers::ControlStatus status = controllers::ControlStatus::kOk;
  ControllerChoice choice;                    ///< the active mode and its leaders
  std::string mode;                           ///< ToString(choice)
  std::vector<hybrid::TransitionRecord> transitions;  ///< fired this step
  std::string reason;                         ///< the selector's guard of the proposal
  double lyapunov = std::numeric_limits<double>::quiet_NaN();  ///< eq. 8 (SBC) / eq. 23 where it applies
};

class FollowerControl {
 public:
  /// [s] how long autonomous navigation heads for a leader's dead-reckoned
  /// position after its last usable estimate.
  static constexpr double kGoalLifetime = 10.0;

  /// Throws std::invalid_argument for a robot that is not a follower of
  /// `scenario`, or bad gains/limits.
  FollowerControl(int robot, const config::ScenarioConfig& scenario, const FormationShape& formation);
  ~FollowerControl();
  FollowerControl(FollowerControl&&) noexcept;

  /// Switches to another formation (TEAM.FORMATION); the next Step re-selects.
  void SetFormation(const FormationShape& formation);
  const FormationShape& formation() const { return formation_; }

  FollowerStep Step(const FollowerInputs& inputs);

  int robot() const { return robot_; }

 private:
  struct Machine;
  controllers::ControlOutput Law(const ControllerChoice& choice, const FollowerInputs& inputs, double* lyapunov);

  int robot_;
  FormationShape formation_;
  controllers::ControllerGains gains_;
  bool feed_forward_ = true;  ///< gains.feed_forward: the leaders' (v, ω) enter the laws
  bool feed_forward_turn_rate_ = true;  ///< gains.feed_forward_turn_rate: ω of the leaders too
  controllers::TruckLimits limits_;
  controllers::CollisionRecoveryParams recovery_;
  double delta_o_;
  /// The desired place's sideways offset past an obstacle beside the path
  /// (pass_clearance.h; switching.pass_clearance_m, 0: off), in SB_ijC and S_ik S_jk C.
  PassClearance pass_;
  double control_period_;
  double transition_time_;  ///< [s] formations.transition_s (0: the polar ramp)
  /// [m/s] its grasp pressure on a carried object (controllers/grasp_pressure.h),
  /// added in the formation modes while its leader moves forward; 0 holding none.
  double grasp_offset_ = 0.0;
  FollowerModeSelector selector_;
  /// Where autonomous navigation heads (header comment), in the body frame.
  struct LeaderGoal {
    controllers::BodyPoint point;
    double relative_heading = 0.0;  ///< θ_i − θ_j [rad]
    controllers::VelocityCommand velocity;  ///< the leader's, as last estimated
    double standoff = 0.5;          ///< [m]
    double age = 0.0;               ///< [s] since the last usable estimate
  };
  void UpdateGoal(const FollowerInputs& inputs, const ControllerChoice& preferred);
  /// The active formation's desired values of leader → this robot.
  SeparationBearing FinalTarget(int leader) const;
  /// [m] the active formation's distance between the centres of leaders
  /// `first` < `second`, for the selector's leaders-in-place rule.
  double LeadersDistance(int first, int second) const;
  /// Those in force at `time_s` and their rates: on a formation change's
  /// reference (header comment).
  TransitionReference DesiredOf(int leader, double time_s) const;
  void StartTransition(const FollowerInputs& inputs);
  struct Transition {
    bool pending = false;  ///< SetFormation was called; starts at the next Step
    double start_time = std::numeric_limits<double>::quiet_NaN();
    std::map<int, SeparationBearing> from;  ///< measured (l, ψ) per leader at the start
  };
  Transition transition_;

  std::unique_ptr<Machine> machine_;
  double previous_v_ = 0.0;
  controllers::VelocityCommand previous_command_;
  double previous_time_ = std::numeric_limits<double>::quiet_NaN();
  std::optional<LeaderGoal> goal_;
};

}  // namespace omniform::formation
