#include "omniform/controllers/config_adapters.h"

#include <stdexcept>

namespace omniform::controllers {

TruckLimits TruckLimitsFromConfig(const config::TruckParams& truck) {
  TruckLimits limits;
  limits.wheelbase = truck.wheelbase;
  limits.max_steering_angle = truck.max_steering_angle;
  limits.max_speed = truck.max_speed;
  limits.max_acceleration = truck.max_acceleration;
  limits.velocity_time_constant = truck.velocity_time_constant;
  return limits;
}

ControllerGains GainsFromConfig(const config::GainsParams& gains) {
  return {gains.k1, gains.k2, gains.ko, gains.d, gains.rejoin_fraction};
}

Pose PoseFromConfig(const config::Pose2& pose) { return {pose.x, pose.y, pose.theta}; }

SegmentSpec SegmentSpecFromConfig(const config::SegmentConfig& segment) {
  SegmentSpec spec;
  switch (segment.type) {
    case config::SegmentType::kLine:
      spec.kind = SegmentKind::kLine;
      break;
    case config::SegmentType::kArc:
      spec.kind = SegmentKind::kArc;
      break;
    case config::SegmentType::kCircle:
      spec.kind = SegmentKind::kCircle;
      break;
    case config::SegmentType::kSinusoid:
      spec.kind = SegmentKind::kSinusoid;
      break;
  }
  spec.speed = segment.speed;
  spec.length = segment.length;
  spec.radius = segment.radius;
  spec.angle = segment.angle;
  spec.duration = segment.duration;
  spec.clockwise = segment.clockwise;
  spec.amplitude = segment.amplitude;
  spec.wavelength = segment.wavelength;
  return spec;
}

ReactiveExplorerParams ExplorerParamsFromConfig(const config::ExplorerParams& explorer) {
  return {explorer.speed, explorer.avoid_distance, explorer.max_turn_rate};
}

LeaderReference LeaderReferenceFromConfig(const config::LeaderConfig& leader, const Pose& start) {
  if (leader.mode != config::LeaderMode::kPath) {
    throw std::invalid_argument("leader reference: leader.mode is explorer, which has no path g(t)");
  }
  std::vector<SegmentSpec> specs;
  specs.reserve(leader.segments.size());
  for (const auto& segment : leader.segments) specs.push_back(SegmentSpecFromConfig(segment));
  return LeaderReference(specs, start);
}

namespace {

Footprint TruckFootprint(const config::RobotConfig& robot) {
  return {PoseFromConfig(robot.start), robot.truck.length, robot.truck.width};
}

}  // namespace

double GraspSpeedOffsetFromConfig(const config::ScenarioConfig& scenario, int robot) {
  const config::RobotConfig& self = scenario.RobotOrThrow(robot);
  const double stiffness = self.truck.velocity_time_constant > 0.0
                               ? self.truck.mass / self.truck.velocity_time_constant
                               : 0.0;
  double offset = 0.0;
  for (const config::ObjectConfig& object : scenario.objects) {
    if (!object.carried || !(object.squeeze > 0.0)) continue;
    const Footprint footprint{{object.x, object.y, object.theta}, object.length, object.width};
    GraspSqueeze grasp;
    grasp.squeeze = object.squeeze;
    for (const config::RobotConfig& other : scenario.robots) {
      const GraspSide side = GraspSideOf(TruckFootprint(other), footprint, object.grasp_margin);
      grasp.pushing += side == GraspSide::kPushing ? 1 : 0;
      grasp.held += side == GraspSide::kHeld ? 1 : 0;
    }
    offset += GraspSpeedOffset(GraspSideOf(TruckFootprint(self), footprint, object.grasp_margin), grasp, stiffness);
  }
  return offset;
}

}  // namespace omniform::controllers
