#include "omniform/controllers/relative_state.h"

#include <cmath>

namespace omniform::controllers {
namespace {

// Plain √(x² + y²): positions are metres, far from overflow, and std::hypot's
// care costs as much as the rest of a convoy step.
double Norm(double x, double y) { return std::sqrt(x * x + y * y); }

}  // namespace

SeparationBearingState SeparationBearingFromPoses(const Pose& leader, const Pose& follower, double d) {
  const double px = follower.x + d * std::cos(follower.theta) - leader.x;
  const double py = follower.y + d * std::sin(follower.theta) - leader.y;
  SeparationBearingState state;
  state.separation = Norm(px, py);
  state.bearing = WrapAngle(std::atan2(py, px) - leader.theta);
  state.relative_heading = WrapAngle(leader.theta - follower.theta);
  return state;
}

Pose FollowerPoseFromSeparationBearing(const Pose& leader, const SeparationBearingState& state, double d) {
  Pose follower;
  follower.theta = WrapAngle(leader.theta - state.relative_heading);
  const double direction = leader.theta + state.bearing;
  follower.x = leader.x + state.separation * std::cos(direction) - d * std::cos(follower.theta);
  follower.y = leader.y + state.separation * std::sin(direction) - d * std::sin(follower.theta);
  return follower;
}

SeparationBearingState SeparationBearingFromFollowerView(double range, double leader_bearing,
                                                         double relative_heading, double d) {
  // O_i → P_j in the follower's frame is (d, 0) − range·(cos β, sin β); the
  // leader's frame is the follower's turned by θ_i − θ_j.
  const double bx = d - range * std::cos(leader_bearing);
  const double by = -range * std::sin(leader_bearing);
  SeparationBearingState state;
  state.separation = Norm(bx, by);
  state.bearing = WrapAngle(std::atan2(by, bx) - relative_heading);
  state.relative_heading = WrapAngle(relative_heading);
  return state;
}

ObstacleState ObstacleStateFromBodyPoint(double x, double y, double d) {
  const double nx = d - x;  // O → P_j in the body frame
  const double ny = -y;
  constexpr double kHalfPi = 1.57079632679489661923;
  ObstacleState state;
  state.distance = Norm(nx, ny);
  // n = (sin θ_o, −cos θ_o) ⇒ angle(n) = θ_o − π/2; in the body frame θ_j = 0.
  state.relative_heading = WrapAngle(std::atan2(ny, nx) + kHalfPi);
  return state;
}

ObstacleState ObstacleStateFromWorldPoint(const Pose& follower, double ox, double oy, double d) {
  const double dx = ox - follower.x;
  const double dy = oy - follower.y;
  const double c = std::cos(follower.theta);
  const double s = std::sin(follower.theta);
  return ObstacleStateFromBodyPoint(c * dx + s * dy, -s * dx + c * dy, d);
}

TriangleState TriangleStateFromPoses(const Pose& r1, const Pose& r2, const Pose& r3, double d) {
  return {SeparationBearingFromPoses(r1, r2, d), SeparationBearingFromPoses(r1, r3, d),
          SeparationBearingFromPoses(r2, r3, d)};
}

}  // namespace omniform::controllers
