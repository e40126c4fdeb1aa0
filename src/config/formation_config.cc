#include "omniform/config/formation_config.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace omniform::config {
namespace {

EdgeConfig ReadEdge(const ConfigNode& n) {
  EdgeConfig e;
  e.from = n.RequiredInt("from", Range::AtLeast(1));
  e.to = n.RequiredInt("to", Range::AtLeast(1));
  e.controller = n.RequiredEnum("controller", EdgeControllerNames());
  if (n.Has("l_m")) e.separation = n.RequiredDouble("l_m", Range::Positive());
  if (n.Has("psi_deg")) e.bearing = n.RequiredAngle("psi_deg", Range::AngleDegrees());
  return e;
}

FormationConfig ReadFormation(const ConfigNode& n) {
  FormationConfig f;
  f.name = n.RequiredString("name");
  for (const ConfigNode& point : n.RequiredSequence("shape")) {
    f.shape.push_back({point.RequiredInt("robot", Range::AtLeast(1)),
                       point.RequiredDouble("x_m"), point.RequiredDouble("y_m")});
  }
  for (const ConfigNode& edge : n.Sequence("edges")) f.edges.push_back(ReadEdge(edge));
  return f;
}

}  // namespace

const EnumNames<EdgeController>& EdgeControllerNames() {
  static const EnumNames<EdgeController> kNames = {
      {"SBC", EdgeController::kSeparationBearing},
      {"SSC", EdgeController::kSeparationSeparation},
      {"DILATION", EdgeController::kDilation},
      {"SDOC", EdgeController::kSeparationObstacle}};
  return kNames;
}

FormationsConfig ReadFormationsConfig(const ConfigNode& n) {
  FormationsConfig f;
  for (const ConfigNode& shape : n.Sequence("shapes")) f.shapes.push_back(ReadFormation(shape));
  f.initial = n.String("initial", f.shapes.empty() ? "" : f.shapes.front().name);
  f.on_obstacle = n.String("on_obstacle", f.on_obstacle);
  f.switch_distance = n.Double("switch_distance_m", f.switch_distance, Range::Positive());
  f.ahead_half_angle = n.Angle("ahead_half_angle_deg", f.ahead_half_angle, Range::OpenClosed(0, 180));
  f.clear_time = n.Double("clear_s", f.clear_time, Range::NonNegative());
  f.transition_time = n.Double("transition_s", f.transition_time, Range::NonNegative());
  return f;
}

GainsParams ReadGainsParams(const ConfigNode& n) {
  GainsParams p;
  p.k1 = n.Double("k1", p.k1, Range::Positive());
  p.k2 = n.Double("k2", p.k2, Range::Positive());
  p.ko = n.Double("ko", p.ko, Range::Positive());
  p.d = n.Double("d_m", p.d, Range::Positive());
  p.feed_forward = n.Bool("feed_forward", p.feed_forward);
  p.feed_forward_turn_rate = n.Bool("feed_forward_turn_rate", p.feed_forward_turn_rate);
  p.rejoin_fraction = n.Double("rejoin_fraction", p.rejoin_fraction, Range::NonNegative());
  return p;
}

SwitchingParams ReadSwitchingParams(const ConfigNode& n) {
  SwitchingParams p;
  p.r1 = n.Double("r1_m", p.r1, Range::Positive());
  p.r2 = n.Double("r2_m", p.r2, Range::Positive());
  p.delta_safe = n.Double("delta_safe_m", p.delta_safe, Range::Positive());
  p.delta_o = n.Double("delta_o_m", p.delta_o, Range::Positive());
  p.dwell = n.Double("dwell_s", p.dwell, Range::NonNegative());
  p.hysteresis = n.Double("hysteresis_m", p.hysteresis, Range::NonNegative());
  p.pass_clearance = n.Double("pass_clearance_m", p.pass_clearance, Range::NonNegative());
  return p;
}

std::string ToString(EdgeController controller) {
  return EnumName(controller, EdgeControllerNames());
}

}  // namespace omniform::config
