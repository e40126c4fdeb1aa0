#pragma once
// FollowerMotionModel: what the follower's own car-like truck did with its
// commands — the input of its leader observer (§V-A, eq. 29's u), which the
// paper takes to be the commanded (v_j, ω_j).
//
// A Clodbuster-like truck does not execute a command at once: its speed lags
// the command (first order, τ, bounded by a_max) and it steers the commanded
// curvature κ = ω_c / v_c, so it turns at κ times its *lagged* speed
// (controllers/car_like_model.h, the simulator's drive). At the paper's gains
// executed − commanded is tenths of a m/s and of a rad/s in the loop: twenty
// times any σ a filter could assume for it and stay informative. This model
// runs the drive on the command history and gives, for each held command,
// the (v, ω) that moves a unicycle along the same arc
// (DriveStep::MeanVelocity), which is what the EKF's transition integrates.
// It keeps only the modelled speed between calls. What it cannot know (a
// truck held back, slip, a push) is left to the EKF's follower σ's.
//
// Units: metres, seconds, radians.

#include <Eigen/Core>

#include "omniform/controllers/truck_limits.h"
#include "omniform/estimators/command_history.h"
#include "omniform/estimators/leader_ekf.h"

namespace omniform::estimators {

class FollowerMotionModel {
 public:
  /// Throws std::invalid_argument for limits that ValidateTruckLimits refuses.
  explicit FollowerMotionModel(const controllers::TruckLimits& limits, double initial_speed = 0.0);

  /// The executed motion while `command` is held for `dt` ≥ 0 s; advances the
  /// modelled speed. A non-finite command is a stop (as the truck takes it);
  /// dt = 0 gives the current speed on the commanded curvature.
  FollowerCommand Executed(const FollowerCommand& command, double dt);

  /// Where the truck got to over `pieces` (each command held for its
  /// duration, through Executed), in the body frame it started in:
  /// (x forward, y left, θ) [m, m, rad], each piece an exact arc.
  Eigen::Vector3d Travel(const CommandPieces& pieces);

  double speed() const { return speed_; }  ///< [m/s] modelled v_j now
  void Reset(double speed = 0.0) { speed_ = speed; }

 private:
  controllers::TruckLimits limits_;
  double speed_;
};

}  // namespace omniform::estimators
