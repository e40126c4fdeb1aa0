#include "omniform/config/world_config.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace omniform::config {

const EnumNames<ObstacleType>& ObstacleTypeNames() {
  static const EnumNames<ObstacleType> kNames = {{"box", ObstacleType::kBox},
                                                 {"polygon", ObstacleType::kPolygon},
                                                 {"disc", ObstacleType::kDisc},
                                                 {"wall", ObstacleType::kWall}};
  return kNames;
}
const EnumNames<FaultType>& FaultTypeNames() {
  static const EnumNames<FaultType> kNames = {{"restrain", FaultType::kRestrain},
                                              {"drop", FaultType::kDrop},
                                              {"delay", FaultType::kDelay},
                                              {"kill_link", FaultType::kKillLink}};
  return kNames;
}

ObstacleConfig ReadObstacleConfig(const ConfigNode& n) {
  ObstacleConfig o;
  o.type = n.RequiredEnum("type", ObstacleTypeNames());
  o.height = n.Double("height_m", o.height, Range::Positive());
  switch (o.type) {
    case ObstacleType::kBox:
      o.x = n.RequiredDouble("x_m");
      o.y = n.RequiredDouble("y_m");
      o.theta = n.Angle("theta_deg", o.theta, Range::AngleDegrees());
      o.length = n.RequiredDouble("length_m", Range::Positive());
      o.width = n.RequiredDouble("width_m", Range::Positive());
      break;
    case ObstacleType::kDisc:
      o.x = n.RequiredDouble("x_m");
      o.y = n.RequiredDouble("y_m");
      o.radius = n.RequiredDouble("radius_m", Range::Positive());
      break;
    case ObstacleType::kPolygon: {
      const std::vector<double> xy = n.Numbers("vertices_m", 6, 16);
      if (xy.size() % 2 != 0) {
        n.Fail("vertices_m", "expected x, y pairs (an even count), got " +
                                 std::to_string(xy.size()) + " numbers");
      }
      double twice_area = 0.0;
      for (std::size_t i = 0; i < xy.size(); i += 2) {
        o.vertices.push_back({xy[i], xy[i + 1]});
        const std::size_t next = (i + 2) % xy.size();
        twice_area += xy[i] * xy[next + 1] - xy[next] * xy[i + 1];
      }
      if (twice_area < 0.0) std::reverse(o.vertices.begin(), o.vertices.end());  // to CCW
      break;
    }
    case ObstacleType::kWall: {
      const std::vector<double> from = n.Numbers("from_m", 2, 2);
      const std::vector<double> to = n.Numbers("to_m", 2, 2);
      o.from = {from[0], from[1]};
      o.to = {to[0], to[1]};
      o.thickness = n.Double("thickness_m", o.thickness, Range::Positive());
      break;
    }
  }
  return o;
}

ObjectConfig ReadObjectConfig(const ConfigNode& n) {
  ObjectConfig o;
  o.x = n.RequiredDouble("x_m");
  o.y = n.RequiredDouble("y_m");
  o.theta = n.Angle("theta_deg", o.theta, Range::AngleDegrees());
  o.length = n.Double("length_m", o.length, Range::Positive());
  o.width = n.Double("width_m", o.width, Range::Positive());
  o.height = n.Double("height_m", o.height, Range::Positive());
  o.mass = n.Double("mass_kg", o.mass, Range::Positive());
  o.friction = n.Double("friction", o.friction, Range::NonNegative());
  o.carried = n.Bool("carried", o.carried);
  o.grasp_margin = n.Double("grasp_margin_m", o.grasp_margin, Range::NonNegative());
  o.squeeze = n.Double("squeeze_n", o.squeeze, Range::NonNegative());
  if (o.squeeze > 0.0 && !o.carried) n.Fail("squeeze_n", "a squeeze needs a carried object (carried: true)");
  return o;
}

const EnumNames<SensingMode>& SensingModeNames() {
  static const EnumNames<SensingMode> kNames = {{"rendered", SensingMode::kRendered},
                                                {"geometric", SensingMode::kGeometric}};
  return kNames;
}

namespace {

constexpr double kDegreesPerRadian = 57.29577951308232;

GeometricSensingParams ReadGeometricSensingParams(const ConfigNode& n) {
  GeometricSensingParams p;
  p.max_range = n.Double("max_range_m", p.max_range, Range::Positive());
  p.min_range = n.Double("min_range_m", p.min_range, Range::NonNegative());
  if (p.min_range >= p.max_range) n.Fail("min_range_m", "expected a number below max_range_m");
  // The YAML spells the bearing's σ in degrees (configs/README.md).
  std::array<double, 2> bearing_deg{p.bearing_sigma[0] * kDegreesPerRadian, p.bearing_sigma[1] * kDegreesPerRadian};
  bearing_deg = n.Array<2>("bearing_sigma_deg", bearing_deg, Range::NonNegative());
  p.bearing_sigma = {bearing_deg[0] / kDegreesPerRadian, bearing_deg[1] / kDegreesPerRadian};
  p.range_sigma = n.Array<2>("range_sigma", p.range_sigma, Range::NonNegative());
  p.detection_probability = n.Double("detection_probability", p.detection_probability, Range::Fraction());
  p.obstacle_range = n.Double("obstacle_range_m", p.obstacle_range, Range::Positive());
  p.obstacle_sigma = n.Double("obstacle_sigma_m", p.obstacle_sigma, Range::NonNegative());
  return p;
}

}  // namespace

SensingParams ReadSensingParams(const ConfigNode& n) {
  SensingParams p;
  p.mode = n.Enum("mode", p.mode, SensingModeNames());
  p.geometric = ReadGeometricSensingParams(n.Map("geometric"));
  p.pixel_noise = n.Double("pixel_noise", p.pixel_noise, Range::Closed(0, 255));
  p.brightness_variation =
      n.Double("brightness_variation", p.brightness_variation, Range::Fraction());
  p.corruption_fraction =
      n.Double("corruption_fraction", p.corruption_fraction, Range::Fraction());
  return p;
}

FaultConfig ReadFaultConfig(const ConfigNode& n) {
  FaultConfig f;
  f.type = n.RequiredEnum("type", FaultTypeNames());
  f.robot = n.RequiredInt("robot", Range::AtLeast(1));
  f.start = n.RequiredDouble("start_s", Range::NonNegative());
  f.end = n.RequiredDouble("end_s", Range::NonNegative());
  if (f.type == FaultType::kDrop) {
    f.probability = n.Double("probability", f.probability, Range::Fraction());
  }
  if (f.type == FaultType::kDelay) f.delay = n.RequiredDouble("delay_s", Range::Positive());
  return f;
}

std::string ToString(ObstacleType type) { return EnumName(type, ObstacleTypeNames()); }
std::string ToString(FaultType type) { return EnumName(type, FaultTypeNames()); }

}  // namespace omniform::config
