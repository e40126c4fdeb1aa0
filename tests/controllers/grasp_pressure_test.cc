// The grasp pressure of distributed manipulation (§VI-B.4;
// controllers/grasp_pressure.h): who holds a carried object from which side,
// each truck's speed offset, and the force balance those offsets make on the
// trucks' first-order drives (force b (v_cmd − v), b = m/τ).
#include "omniform/controllers/grasp_pressure.h"

#include <gtest/gtest.h>

#include <cmath>

namespace omniform::controllers {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kStiffness = 20.0;  // N s/m: a 3 kg truck lagging 0.15 s

// configs/paper_box.yaml: the 0.4 m × 0.6 m box behind R1, R2 and R3 behind it.
const Footprint kBox{{-0.46, 0.0, 0.0}, 0.4, 0.6};
Footprint Truck(double x, double y, double theta) { return {{x, y, theta}, 0.5, 0.3}; }

TEST(GraspPressure, TheTruckAheadIsHeldAndTheTrucksBehindPush) {
  EXPECT_EQ(GraspSide::kHeld, GraspSideOf(Truck(0.0, 0.0, 0.0), kBox, 0.1));
  EXPECT_EQ(GraspSide::kPushing, GraspSideOf(Truck(-0.92, 0.22, 0.0), kBox, 0.1));
  EXPECT_EQ(GraspSide::kPushing, GraspSideOf(Truck(-0.92, -0.22, 0.0), kBox, 0.1));
  // Facing away from the box behind it: its rear bumper holds it.
  EXPECT_EQ(GraspSide::kHeld, GraspSideOf(Truck(-0.95, 0.0, kPi), kBox, 0.1));
  // Beyond the grasp margin, or beside the box: no hold.
  EXPECT_EQ(GraspSide::kNone, GraspSideOf(Truck(0.2, 0.0, 0.0), kBox, 0.1));
  EXPECT_EQ(GraspSide::kNone, GraspSideOf(Truck(-0.46, 0.8, 0.0), kBox, 0.1));
  // The grasp region turns with the object.
  const Footprint straight{{0.0, 0.0, 0.0}, 0.4, 0.6}, turned{{0.0, 0.0, kPi / 2}, 0.4, 0.6};  // 0.6 m along x
  EXPECT_EQ(GraspSide::kNone, GraspSideOf(Truck(-0.58, 0.0, 0.0), straight, 0.05));
  EXPECT_EQ(GraspSide::kPushing, GraspSideOf(Truck(-0.58, 0.0, 0.0), turned, 0.05));
}

TEST(GraspPressure, OffsetsPressEveryHeldTruckBySqueezeAndAddNoNetForce) {
  const GraspSqueeze grasp{0.5, /*pushing=*/2, /*held=*/1};
  const double held = GraspSpeedOffset(GraspSide::kHeld, grasp, kStiffness);
  const double pushing = GraspSpeedOffset(GraspSide::kPushing, grasp, kStiffness);
  EXPECT_DOUBLE_EQ(-0.025, held);     // −F_s / b
  EXPECT_DOUBLE_EQ(0.0125, pushing);  // n_held F_s / (n_pushing b)
  // On a grasp moving at its pace V, each drive's force is b · offset: the
  // held truck is pushed back on by F_s, the offsets sum to no net force
  // (the object's friction stays with the laws).
  EXPECT_NEAR(-0.5, kStiffness * held, 1e-12);
  EXPECT_NEAR(0.0, kStiffness * (held + 2 * pushing), 1e-12);
  // Two held, three pushing: each held truck still feels F_s.
  const GraspSqueeze wide{0.6, 3, 2};
  EXPECT_NEAR(-0.6, kStiffness * GraspSpeedOffset(GraspSide::kHeld, wide, kStiffness), 1e-12);
  EXPECT_NEAR(0.0,
              2 * GraspSpeedOffset(GraspSide::kHeld, wide, kStiffness) +
                  3 * GraspSpeedOffset(GraspSide::kPushing, wide, kStiffness),
              1e-12);
}

TEST(GraspPressure, NoSqueezeWithoutTrucksOnBothSidesOrADriveWithLag) {
  EXPECT_EQ(0.0, GraspSpeedOffset(GraspSide::kNone, {0.5, 2, 1}, kStiffness));
  EXPECT_EQ(0.0, GraspSpeedOffset(GraspSide::kHeld, {0.0, 2, 1}, kStiffness));
  EXPECT_EQ(0.0, GraspSpeedOffset(GraspSide::kPushing, {0.5, 2, 0}, kStiffness));  // nothing to press against
  EXPECT_EQ(0.0, GraspSpeedOffset(GraspSide::kHeld, {0.5, 0, 1}, kStiffness));
  EXPECT_EQ(0.0, GraspSpeedOffset(GraspSide::kHeld, {0.5, 2, 1}, 0.0));
  EXPECT_EQ(0.0, GraspSpeedOffset(GraspSide::kHeld, {0.5, 2, 1}, INFINITY));
}

TEST(GraspPressure, PressureChangesTheSpeedAndKeepsTheCurvatureAndPaceUndoesIt) {
  const VelocityCommand pace{0.2, 0.05};  // g(t)'s arc: κ = 0.25 /m
  const VelocityCommand held = WithGraspPressure(pace, -0.025);
  EXPECT_DOUBLE_EQ(0.175, held.v);
  EXPECT_NEAR(0.25, held.omega / held.v, 1e-12);
  const VelocityCommand back = GraspPace(held, -0.025);
  EXPECT_NEAR(pace.v, back.v, 1e-12);
  EXPECT_NEAR(pace.omega, back.omega, 1e-12);
  const VelocityCommand pushing = WithGraspPressure(pace, 0.0125);
  EXPECT_NEAR(0.2125, pushing.v, 1e-12);
  EXPECT_NEAR(pace.omega, GraspPace(pushing, 0.0125).omega, 1e-12);
  // Not forward: no pressure, nothing to undo.
  const VelocityCommand stopped{0.0, 0.0}, reversing{-0.1, 0.02};
  EXPECT_EQ(0.0, WithGraspPressure(stopped, 0.0125).v);
  EXPECT_EQ(-0.1, WithGraspPressure(reversing, -0.025).v);
  EXPECT_EQ(-0.1, GraspPace(reversing, 0.0125).v);
  // A pace slower than the hold-back stops the truck rather than reversing it.
  EXPECT_EQ(0.0, WithGraspPressure({0.01, 0.0}, -0.025).v);
}

}  // namespace
}  // namespace omniform::controllers
