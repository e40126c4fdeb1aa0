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

Eigen::Vector3d FollowerMotionModel::Travel(const CommandPieces& pieces) {
  Eigen::Vector3d pose(0, 0, 0);
  for (const auto& [duration, command] : pieces) {
    const FollowerCommand moved = Executed(command, duration);
    const double turn = moved.omega * duration;
    // The chord of the arc, in the body frame at the arc's start.
    const double half = 0.5 * turn;
    const double chord = std::abs(half) > 1e-9 ? moved.v * duration * std::sin(half) / half : moved.v * duration;
    const double heading = pose.z() + half;
    pose.x() += chord * std::cos(heading);
    pose.y() += chord * std::sin(heading);
    pose.z() += turn;
  }
  return pose;
}

}  // namespace omniform::estimators
