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

}  // namespace omniform::controllers
