#pragma once
// The unicycle kinematics of paper eq. 1, ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω,
// as an integrable model: exact integration over a step of constant command,
// and a fourth-order Runge–Kutta step of a whole team under state feedback
// (a controller evaluated at every stage), which the closed-loop tests use.
//
// Units: metres, seconds, radians; poses in the world frame.

#include <cstddef>
#include <vector>

#include "omniform/controllers/controller_types.h"

namespace omniform::controllers {

/// Time derivative of a pose under eq. 1.
struct PoseRate {
  double x = 0.0;      ///< [m/s]
  double y = 0.0;      ///< [m/s]
  double theta = 0.0;  ///< [rad/s]
};

/// Eq. 1.
PoseRate UnicycleRate(const Pose& pose, const VelocityCommand& command);

/// The pose after `dt` seconds (dt may be negative) of constant `command`:
/// the exact arc (a straight segment when ω = 0). θ is not wrapped, so that
/// integrated headings stay continuous.
Pose StepUnicycle(const Pose& pose, const VelocityCommand& command, double dt);

/// One RK4 step of dt for n unicycles under feedback: `feedback(offset,
/// poses, commands)` fills commands (size n) from poses (size n) at time
/// offset ∈ {0, dt/2, dt/2, dt} into the step (for time-varying inputs such as
/// a leader's g(t)); it is called at each of the four stages, so a smooth
/// feedback law is integrated with O(dt⁴) error. θ is not wrapped.
template <typename Feedback>
void StepTeamRk4(std::vector<Pose>& poses, Feedback&& feedback, double dt) {
  const std::size_t n = poses.size();
  std::vector<VelocityCommand> commands(n);
  std::vector<Pose> stage(n);
  std::vector<PoseRate> k[4];
  const double weights[4] = {0.5, 0.5, 1.0, 0.0};
  const double offsets[4] = {0.0, 0.5 * dt, 0.5 * dt, dt};
  for (int s = 0; s < 4; ++s) {
    const std::vector<Pose>& at = s == 0 ? poses : stage;
    feedback(offsets[s], at, commands);
    k[s].resize(n);
    for (std::size_t i = 0; i < n; ++i) k[s][i] = UnicycleRate(at[i], commands[i]);
    if (s == 3) break;
    for (std::size_t i = 0; i < n; ++i) {
      stage[i] = {poses[i].x + weights[s] * dt * k[s][i].x, poses[i].y + weights[s] * dt * k[s][i].y,
                  poses[i].theta + weights[s] * dt * k[s][i].theta};
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    poses[i].x += dt / 6.0 * (k[0][i].x + 2.0 * k[1][i].x + 2.0 * k[2][i].x + k[3][i].x);
    poses[i].y += dt / 6.0 * (k[0][i].y + 2.0 * k[1][i].y + 2.0 * k[2][i].y + k[3][i].y);
    poses[i].theta += dt / 6.0 * (k[0][i].theta + 2.0 * k[1][i].theta + 2.0 * k[2][i].theta + k[3][i].theta);
  }
}

}  // namespace omniform::controllers
