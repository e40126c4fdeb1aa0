#include "omniform/estimators/follower_motion_model.h"

#include <cmath>

#include "omniform/controllers/car_like_model.h"

namespace omniform::estimators {

FollowerMotionModel::FollowerMotionModel(const controllers::TruckLimits& limits, double initial_speed)
    : limits_(limits), speed_(initial_speed) {
  controllers::ValidateTruckLimits(limits_);
}

FollowerCommand FollowerMotionModel::Executed(const FollowerCommand& command, double dt) {
  const controllers::DriveStep drive = controllers::CarLikeTruck::Drive(speed_, {command.v, command.omega}, limits_, dt);
  if (!(dt > 0.0)) return {speed_, drive.curvature * speed_};
  speed_ = drive.speed;
  const controllers::VelocityCommand mean = drive.MeanVelocity(dt);
  return {mean.v, mean.omega};
}

}  // namespace omniform::estimators
