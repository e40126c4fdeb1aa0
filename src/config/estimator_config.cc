#include "omniform/config/estimator_config.h"

#include <string>

namespace omniform::config {
namespace {

constexpr double kDegreesPerRadian = 57.29577951308232;

LeaderObserverConfig ReadLeaderObserverConfig(const ConfigNode& n) {
  LeaderObserverConfig c;
  c.leader_acceleration_sigma =
      n.Double("leader_acceleration_sigma_mps2", c.leader_acceleration_sigma, Range::NonNegative());
  c.leader_angular_acceleration_sigma = n.Angle("leader_angular_acceleration_sigma_deg_s2",
                                                c.leader_angular_acceleration_sigma, Range::NonNegative());
  c.follower_speed_sigma = n.Double("follower_speed_sigma_mps", c.follower_speed_sigma, Range::NonNegative());
  c.follower_turn_rate_sigma =
      n.Angle("follower_turn_rate_sigma_deg_s", c.follower_turn_rate_sigma, Range::NonNegative());
  c.gate_chi_square = n.Double("gate_chi_square", c.gate_chi_square, Range::Positive());
  c.max_consecutive_rejections =
      n.Int("max_consecutive_rejections", c.max_consecutive_rejections, Range::AtLeast(1));
  c.lost_after = n.Double("lost_after_s", c.lost_after, Range::Positive());
  c.use_leader_detections = n.Bool("use_leader_detections", c.use_leader_detections);
  c.use_leader_commands = n.Bool("use_leader_commands", c.use_leader_commands);
  c.compensate_truck_lag = n.Bool("compensate_truck_lag", c.compensate_truck_lag);
  c.follower_fault_hypothesis = n.Bool("follower_fault_hypothesis", c.follower_fault_hypothesis);
  c.leader_command_speed_sigma =
      n.Double("leader_command_speed_sigma_mps", c.leader_command_speed_sigma, Range::Positive());
  c.leader_command_turn_rate_sigma =
      n.Angle("leader_command_turn_rate_sigma_deg_s", c.leader_command_turn_rate_sigma, Range::Positive());
  return c;
}

TeamLocalizerConfig ReadTeamLocalizerConfig(const ConfigNode& n) {
  TeamLocalizerConfig c;
  // An equilateral triangle's smallest angle is 60°: a threshold there or above
  // would never triangulate.
  c.min_interior_angle = n.Angle("min_interior_angle_deg", c.min_interior_angle, Range{0.0, 60.0, true, true});
  c.angle_hysteresis = n.Angle("angle_hysteresis_deg", c.angle_hysteresis, Range{0.0, 60.0, true, true});
  if (c.min_interior_angle + c.angle_hysteresis >= 60.0 / kDegreesPerRadian) {
    n.Fail("angle_hysteresis_deg",
           "expected min_interior_angle_deg + angle_hysteresis_deg < 60, got " +
               std::to_string(c.min_interior_angle * kDegreesPerRadian) + " + " +
               std::to_string(c.angle_hysteresis * kDegreesPerRadian));
  }
  c.visibility_dwell = n.Int("visibility_dwell_frames", c.visibility_dwell, Range::AtLeast(1));
  c.wait = n.Double("wait_s", c.wait, Range::OpenClosed(0, 1));
  return c;
}

}  // namespace

const EnumNames<ControllerInput>& ControllerInputNames() {
  static const EnumNames<ControllerInput> kNames = {{"leader_observer", ControllerInput::kLeaderObserver},
                                                    {"team_localizer", ControllerInput::kTeamLocalizer}};
  return kNames;
}

EstimatorConfig ReadEstimatorConfig(const ConfigNode& n) {
  EstimatorConfig c;
  c.controller_input = n.Enum("controller_input", c.controller_input, ControllerInputNames());
  c.stale_input_age = n.Double("stale_input_age_s", c.stale_input_age, Range::OpenClosed(0, 10));
  c.leader_observer = ReadLeaderObserverConfig(n.Map("leader_observer"));
  c.team_localizer = ReadTeamLocalizerConfig(n.Map("team_localizer"));
  return c;
}

}  // namespace omniform::config
