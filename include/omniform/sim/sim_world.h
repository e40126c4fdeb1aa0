#pragma once
// SimWorld: the Box2D 2.4 world that stands in for the Clodbuster trucks
// (docs/DESIGN.md "Simulator"). Headless, pure: no threads, no
// I/O, no clock — Step() advances simulated time.
//
// Top-down, no gravity along z in Box2D's plane; "ground" effects are
// modelled: each truck is a box of length × width whose centre (x, y) is the
// pose point of eq. 1. Every physics step its drive (sim::TruckDrive):
//  - turns the held command (v_c, ω_c) into a speed target and a steering
//    curvature as controllers::CarLikeTruck does (|φ| ≤ φ_max, so a minimum
//    turning radius; first-order speed response with time constant τ and
//    acceleration limit; a car cannot turn on the spot);
//  - applies the impulse that gives the body that forward speed and the
//    angular velocity v κ, the forward part bounded by the motor force
//    m · a_max (a blocked truck pushes with that force, it does not tunnel);
//  - removes the sideways velocity with an impulse bounded by tyre friction
//    μ_tyre m g (no sideways sliding in normal driving).
// A stopped truck (command (0, 0)) that Box2D has put to sleep gets no
// impulse and costs nothing until a command or a contact wakes it.
// The pose point is idealized as the point without lateral slip (on a real
// car it is the rear axle; here it is the chassis centre: the chassis sits
// L/2 further back along the path than on the truck, nothing else changes).
// Movable objects slide on the floor: a friction joint to the ground holds
// them back with μ m g (and the matching torque).
//
// Deterministic: the same config gives the same trajectory to the bit (Box2D
// is deterministic for the same inputs in the same order; this class adds no
// randomness). Time is counted in whole physics steps.
//
// Physics step (run.physics_step_s): 2 ms by default. Every property the
// tests check (speed lag, turning radius, slip, walls, box pushing) holds
// from 2 ms to 10 ms; a large swarm (hundreds of trucks, where Box2D's
// per-body cost rules) should take 5–10 ms: still 5–10 steps per 50 ms
// control period, and 2.5–5× less work than at 2 ms.
//
// Box2D 2.4.1 times each island of each step with two clock reads or more
// for its b2Profile (b2_island.cpp); with one island per free truck that was
// the larger part of a step. sim_world.cc therefore defines b2Timer as a
// no-op for the whole process (the packaged libbox2d calls it through its
// PLT): b2World::GetProfile() reads zeros, nothing else changes.
// Units: metres, seconds, radians, kilograms; world frame as in the config.

#include <box2d/box2d.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "omniform/config/scenario_config.h"
#include "omniform/controllers/controller_types.h"
#include "omniform/controllers/truck_limits.h"
#include "omniform/sim/truck_drive.h"

namespace omniform::sim {

/// What touched what (begin-contact events since the start).
struct ContactCounts {
  uint64_t robot_robot = 0;
  uint64_t robot_obstacle = 0;
  uint64_t robot_object = 0;
};

struct TruckState {
  controllers::Pose pose;   ///< world frame
  double speed = 0.0;       ///< [m/s] forward velocity of the pose point
  double lateral_speed = 0.0;  ///< [m/s] sideways velocity of the pose point (slip)
  double angular_velocity = 0.0;  ///< [rad/s]
  bool restrained = false;
  bool in_contact = false;  ///< touching an obstacle, an object or another truck now
};

struct ObjectState {
  controllers::Pose pose;
  double speed = 0.0;  ///< [m/s] |velocity|
  bool in_contact = false;  ///< touched by a truck now (contact_robots not empty)
  std::vector<int> contact_robots;  ///< ids (1..n) of the trucks touching it now, ascending
};

class SimWorld {
 public:
  /// Tyre friction coefficient that bounds the sideways (and turning) impulse.
  static constexpr double kTyreFriction = TruckDrive::kTyreFriction;
  static constexpr double kGravity = TruckDrive::kGravity;  ///< [m/s²]

  /// Builds the world of `scenario` (robots at their start poses, obstacles,
  /// objects). Throws std::invalid_argument for geometry Box2D cannot take.
  explicit SimWorld(const config::ScenarioConfig& scenario);
  ~SimWorld();
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  int robot_count() const { return static_cast<int>(trucks_.size()); }
  int object_count() const { return static_cast<int>(objects_.size()); }
  double physics_step() const { return physics_step_; }
  /// Simulated time [s] = steps × physics_step.
  double time() const { return static_cast<double>(steps_) * physics_step_; }
  int64_t steps() const { return steps_; }

  /// The command robot 1..n holds from now on (a non-finite one is a stop).
  void SetCommand(int robot, const controllers::VelocityCommand& command);
  const controllers::VelocityCommand& command(int robot) const;
  /// Holds robot in place (kinematic, zero velocity) while `restrained`.
  void SetRestrained(int robot, bool restrained);

  /// Advances by `duration` seconds, rounded to whole physics steps (≥ 0).
  void Step(double duration);

  TruckState Truck(int robot) const;
  ObjectState Object(int index) const;
  const ContactCounts& contacts() const { return contacts_; }
  const controllers::TruckLimits& limits(int robot) const;
  /// The Box2D world, for renderers and ray casts (read-only use).
  const b2World& world() const { return *world_; }

 private:
  struct TruckBody;
  struct ObjectBody;
  class ContactRecorder;

  void Drive(TruckBody& truck);
  void PhysicsStep();

  std::unique_ptr<b2World> world_;
  std::unique_ptr<ContactRecorder> recorder_;
  b2Body* ground_ = nullptr;
  std::vector<std::unique_ptr<TruckBody>> trucks_;
  std::vector<std::unique_ptr<ObjectBody>> objects_;
  double physics_step_ = 0.002;
  int64_t steps_ = 0;
  ContactCounts contacts_;
};

}  // namespace omniform::sim
