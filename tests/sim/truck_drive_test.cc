// The per-step drive of a simulated truck against the car-like model it
// stands for (controllers::CarLikeTruck) and the bounds of sim_world.h.
#include "omniform/sim/truck_drive.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "omniform/controllers/car_like_model.h"

namespace omniform::sim {
namespace {

constexpr double kMass = 3.0, kInertia = 0.085, kHalfLength = 0.25;

TEST(TruckDrive, SpeedAfterOneStepIsTheCarLikeModelsToTheBit) {
  // A sweep through every branch of the closed form: no ramp, a ramp that
  // ends inside the step, a ramp longer than the step, τ = 0, speeds beyond
  // the limit (a shoved truck), reverse.
  for (const double tau : {0.15, 0.0, 0.02}) {
    controllers::TruckLimits limits;
    limits.velocity_time_constant = tau;
    for (const double step : {0.002, 0.005, 0.05}) {
      TruckDrive drive(limits, kMass, kInertia, kHalfLength, step);
      for (const double command_v : {-1.5, -0.4, 0.0, 0.02, 0.6, 1.0, 3.0}) {
        const controllers::VelocityCommand command{command_v, 0.3};
        drive.SetCommand(command);
        for (double v0 = -1.0; v0 <= 1.0; v0 += 0.0625) {
          controllers::CarLikeTruck model(limits, controllers::Pose{}, v0);
          model.Step(command, step);
          ASSERT_EQ(model.speed(), drive.SpeedAfterStep(v0))
              << "tau " << tau << " step " << step << " v_c " << command_v << " v0 " << v0;
        }
        // Faster than the limit (pushed): as the model from the limit.
        controllers::CarLikeTruck model(limits, controllers::Pose{}, limits.max_speed);
        model.Step(command, step);
        EXPECT_EQ(model.speed(), drive.SpeedAfterStep(1.7));
      }
    }
  }
}

TEST(TruckDrive, CurvatureIsTheModelsAndAStopCannotTurn) {
  const controllers::TruckLimits limits;
  TruckDrive drive(limits, kMass, kInertia, kHalfLength, 0.002);
  for (const controllers::VelocityCommand command :
       {controllers::VelocityCommand{0.5, 0.2}, {0.5, 5.0}, {-0.3, 0.4}, {0.0, 1.0}, {1e-7, 1.0}}) {
    drive.SetCommand(command);
    EXPECT_EQ(controllers::CarLikeTruck::CurvatureForCommand(command, limits), drive.curvature());
    EXPECT_LE(std::abs(drive.curvature()), limits.MaxCurvature());
  }
  drive.SetCommand({0.0, 1.0});
  EXPECT_EQ(0.0, drive.Impulse(0.0, 0.0, 0.0).angular);  // no turning on the spot
  EXPECT_FALSE(drive.Idle());
  drive.SetCommand({std::numeric_limits<double>::quiet_NaN(), 1.0});
  EXPECT_TRUE(drive.Idle());
  EXPECT_EQ(0.0, drive.command().v);
  EXPECT_EQ(0.0, drive.command().omega);
}

TEST(TruckDrive, ImpulsesAreBoundedByMotorAndTyres) {
  const controllers::TruckLimits limits;
  const double step = 0.002;
  TruckDrive drive(limits, kMass, kInertia, kHalfLength, step);
  drive.SetCommand({1.0, 0.0});
  // Blocked (the body did not move last step although driven): the motor
  // pushes with at most m a_max, never more, whatever the error.
  const DriveImpulse blocked = drive.Impulse(0.0, 0.0, 0.0);
  EXPECT_NEAR(kMass * limits.max_acceleration * step, blocked.forward, 1e-15);
  // Small errors are removed in one step: the sideways slip entirely.
  const DriveImpulse slip = drive.Impulse(0.0, 0.01, 0.0);
  EXPECT_NEAR(-kMass * 0.01, slip.lateral, 1e-15);
  // A violent shove sideways: tyre friction μ m g dt, and no more.
  const DriveImpulse shoved = drive.Impulse(0.0, -5.0, 40.0);
  EXPECT_NEAR(TruckDrive::kTyreFriction * kMass * TruckDrive::kGravity * step, shoved.lateral, 1e-15);
  EXPECT_NEAR(-TruckDrive::kTyreFriction * kMass * TruckDrive::kGravity * step * kHalfLength, shoved.angular, 1e-15);
}

TEST(TruckDrive, BadTruckIsAnError) {
  controllers::TruckLimits limits;
  EXPECT_THROW(TruckDrive(limits, 0.0, kInertia, kHalfLength, 0.002), std::invalid_argument);
  EXPECT_THROW(TruckDrive(limits, kMass, kInertia, kHalfLength, 0.0), std::invalid_argument);
  limits.max_speed = -1.0;
  EXPECT_THROW(TruckDrive(limits, kMass, kInertia, kHalfLength, 0.002), std::invalid_argument);
}

}  // namespace
}  // namespace omniform::sim
