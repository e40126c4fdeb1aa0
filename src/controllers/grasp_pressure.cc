#include "omniform/controllers/grasp_pressure.h"

#include <algorithm>
#include <cmath>

namespace omniform::controllers {

namespace {

// `point` in the rectangle `region` grown by `margin` on every side.
bool InGrownFootprint(const Footprint& region, double margin, double x, double y) {
  const double c = std::cos(region.pose.theta), s = std::sin(region.pose.theta);
  const double dx = x - region.pose.x, dy = y - region.pose.y;
  const double along = c * dx + s * dy, across = -s * dx + c * dy;
  return std::abs(along) <= 0.5 * region.length + margin && std::abs(across) <= 0.5 * region.width + margin;
}

}  // namespace

GraspSide GraspSideOf(const Footprint& truck, const Footprint& object, double grasp_margin) {
  const double c = std::cos(truck.pose.theta), s = std::sin(truck.pose.theta);
  const double half = 0.5 * truck.length;
  if (InGrownFootprint(object, grasp_margin, truck.pose.x + half * c, truck.pose.y + half * s)) {
    return GraspSide::kPushing;
  }
  if (InGrownFootprint(object, grasp_margin, truck.pose.x - half * c, truck.pose.y - half * s)) {
    return GraspSide::kHeld;
  }
  return GraspSide::kNone;
}

double GraspSpeedOffset(GraspSide side, const GraspSqueeze& grasp, double drive_stiffness) {
  if (side == GraspSide::kNone || !(grasp.squeeze > 0.0) || grasp.pushing < 1 || grasp.held < 1) return 0.0;
  if (!(drive_stiffness > 0.0) || !std::isfinite(drive_stiffness)) return 0.0;
  if (side == GraspSide::kHeld) return -grasp.squeeze / drive_stiffness;
  return grasp.held * grasp.squeeze / (grasp.pushing * drive_stiffness);
}

VelocityCommand WithGraspPressure(const VelocityCommand& pace, double offset) {
  if (!(pace.v > 0.0) || offset == 0.0 || !std::isfinite(offset)) return pace;
  const double v = std::max(0.0, pace.v + offset);
  return {v, pace.omega * v / pace.v};
}

VelocityCommand GraspPace(const VelocityCommand& command, double offset) {
  if (!(command.v > 0.0) || offset == 0.0 || !std::isfinite(offset) || !(command.v > offset)) return command;
  const double v = command.v - offset;
  return {v, command.omega * v / command.v};
}

}  // namespace omniform::controllers
