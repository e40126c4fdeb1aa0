#pragma once
// Types shared by every control law of paper §III (Das et al., IEEE T-RA 2002):
// poses, velocity commands, gains, the status of a feedback-linearized law and
// the thresholds that declare its decoupling matrix singular.
//
// Units: metres, seconds, radians. Frames: a Pose is in the world frame
// (x, y in metres, θ from the world x axis, counter-clockwise); a robot's body
// frame has x forward and y to the left.

namespace omniform::controllers {

/// A robot's pose x_i = (x_i, y_i, θ_i) ∈ SE(2) in the world frame (eq. 1).
struct Pose {
  double x = 0.0;      ///< [m]
  double y = 0.0;      ///< [m]
  double theta = 0.0;  ///< [rad] heading
};

/// The input u = (v, ω) of a velocity-controlled robot (eq. 1).
struct VelocityCommand {
  double v = 0.0;      ///< [m/s] linear velocity along the heading (< 0: reversing)
  double omega = 0.0;  ///< [rad/s] angular velocity, > 0 counter-clockwise
};

/// A point in a robot's body frame (x forward, y left), from its centre O_i.
struct BodyPoint {
  double x = 0.0;  ///< [m]
  double y = 0.0;  ///< [m]
};

/// Gains of the feedback-linearized laws (paper §III). Every law throws
/// std::invalid_argument naming the gain when one is not finite and > 0.
struct ControllerGains {
  double k1 = 1.0;  ///< [1/s] separation gain (eqs. 3, 13, 16, 21)
  double k2 = 1.0;  ///< [1/s] bearing gain (eqs. 3, 16, 21)
  double ko = 1.0;  ///< [1/s] obstacle-distance gain of SDoC (eq. 13)
  double d = 0.1;   ///< [m] offset of the reference point P_j ahead of the robot's centre
  /// s of SB_ijC's rejoin weight on k2 (separation_bearing_controller.h), ≥ 0;
  /// 0: the paper's constant k2.
  double rejoin_fraction = 0.0;
  /// [m/s²] ≥ 0: the braking bound of SB_ijC's rejoin
  /// (separation_bearing_controller.h), the deceleration the truck has; 0:
  /// no bound, the paper's law.
  double closing_deceleration = 0.0;
  /// [s] ≥ 0: what passes before a lower speed command takes effect (the
  /// truck's lag τ and half a control period, the mean delay of a command
  /// held over its period) in that bound.
  double closing_delay = 0.0;
};

/// When a law refuses to invert its decoupling matrix G (Remark 2; SSC with
/// collinear robots; l → 0). Each law documents which matrix it tests.
///
/// The test is made on G with its physical scales removed — each row divided
/// by its norm and the ω column divided by d — so that the number depends on
/// the geometry only, not on the units or on d: for the 2×2 blocks of this
/// paper the normalized matrix has unit rows at angle α, |det| = |sin α| and
/// cond = (1 + |cos α|) / |sin α| ≈ 2 / |sin α|. The default 100 refuses a
/// block whose two constraint directions are within 1.15° of collinear; there
/// the commanded speeds would be ≈ 50× the error terms and saturate anyway.
struct SingularityParams {
  double max_condition_number = 100.0;  ///< 2-norm condition number of the normalized block
  double min_separation = 0.01;         ///< [m] below it a bearing ψ (or δ's direction) is undefined
};

enum class ControlStatus {
  kOk,        ///< the command realizes ż = p (before any saturation)
  kSingular,  ///< decoupling matrix ill-conditioned or l, δ below min_separation: command is
              ///< zero, never an inverse; the switching logic must leave this mode
  kInvalidState,  ///< a state, target or velocity input was not finite: command is zero
};

/// What a law returns for one robot.
struct ControlOutput {
  ControlStatus status = ControlStatus::kOk;
  VelocityCommand command;        ///< zero when status is kSingular
  double condition_number = 1.0;  ///< of the normalized block tested (+inf when singular)
};

/// What a three-robot law (dilation, SSC) returns: one output per follower,
/// each with its own status (R_2's block does not depend on R_3's).
struct TriangleControlOutput {
  ControlOutput r2;
  ControlOutput r3;
};

/// Angle wrapped into (-π, π].
double WrapAngle(double angle);

/// "ok", "singular", "invalid_state".
const char* ToString(ControlStatus status);

/// Throws std::invalid_argument ("ControllerGains.k1 must be finite and > 0, got -1")
/// unless every gain and d is finite and > 0.
void ValidateGains(const ControllerGains& gains);

}  // namespace omniform::controllers
