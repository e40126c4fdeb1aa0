#pragma once
// TruckDrive: what one truck's motor and tyres do in one physics step of
// SimWorld (docs/DESIGN.md "Simulator"; sim_world.h says how the world uses it). Pure:
// no Box2D, no threads, no clock.
//
// For the held command (v_c, ω_c) and the body's velocity now (forward v,
// sideways v_lat, turn rate ω, all in the truck's frame) it returns three
// impulses:
//  - forward  m (v⁺ − v), |·| ≤ m a_max dt: the motor drives the body to the
//    speed v⁺ the car-like model reaches after one step from v (the
//    first-order response of controllers::CarLikeTruck: v̇ = clamp((u − v)/τ,
//    ±a_max), u = clamp(v_c, ±v_max), integrated in closed form — the same
//    formula, so the same bits, as CarLikeTruck::Step); bounded by the motor
//    force, so a blocked truck pushes, it does not tunnel;
//  - sideways −m v_lat, |·| ≤ μ_tyre m g dt: no sideways sliding;
//  - angular  I (v⁺ κ − ω), |·| ≤ μ_tyre m g dt · L/2: the turn of the
//    steered curvature κ = CarLikeTruck::CurvatureForCommand (|κ| ≤ tan φ_max
//    / L: the turning-radius limit; κ = 0 below 1e-6 m/s: no turning on the
//    spot).
// Everything that depends only on the command or on dt (κ, u, e^{−dt/τ}, the
// impulse bounds) is computed once, when the command or the truck is set, not
// every step: a swarm of 1000 trucks steps 20 000 times per simulated second.
//
// Units: metres, seconds, radians, kilograms; impulses in N·s and N·m·s.

#include "omniform/controllers/controller_types.h"
#include "omniform/controllers/truck_limits.h"

namespace omniform::sim {

struct DriveImpulse {
  double forward = 0.0;  ///< [N s] along the truck's heading
  double lateral = 0.0;  ///< [N s] to the truck's left
  double angular = 0.0;  ///< [N m s] counter-clockwise
};

class TruckDrive {
 public:
  static constexpr double kTyreFriction = 1.0;  ///< μ_tyre: bounds the sideways and turning impulses
  static constexpr double kGravity = 9.81;      ///< [m/s²]

  /// `limits` must satisfy controllers::ValidateTruckLimits (throws
  /// std::invalid_argument otherwise); mass [kg], inertia [kg m²] about the
  /// pose point, half_length [m] and physics_step [s] must be > 0 (throws).
  TruckDrive(const controllers::TruckLimits& limits, double mass, double inertia, double half_length,
             double physics_step);

  /// Holds `command` from now on; a non-finite one is a stop (0, 0).
  void SetCommand(const controllers::VelocityCommand& command);
  const controllers::VelocityCommand& command() const { return command_; }
  /// True for the stop command (0, 0): nothing to drive, the body may sleep.
  bool Idle() const { return command_.v == 0.0 && command_.omega == 0.0; }
  /// κ [1/m] of the held command.
  double curvature() const { return curvature_; }

  /// v⁺ [m/s]: the speed after one step from `speed` (clamped to ±v_max
  /// first, so that a blocked or shoved truck does not wind up).
  double SpeedAfterStep(double speed) const;

  /// The impulses of one step for the body's velocity now (truck frame).
  DriveImpulse Impulse(double forward_speed, double lateral_speed, double angular_velocity) const;

  const controllers::TruckLimits& limits() const { return limits_; }

 private:
  controllers::TruckLimits limits_;
  double mass_;
  double inertia_;
  double step_;
  double decay_;        // e^{−dt/τ} (0 when τ = 0)
  double max_drive_;    // m a_max dt
  double max_tyre_;     // μ m g dt
  double max_turn_;     // μ m g dt L/2
  controllers::VelocityCommand command_;
  double target_ = 0.0;     // u
  double curvature_ = 0.0;  // κ
};

}  // namespace omniform::sim
