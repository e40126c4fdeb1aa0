#include "omniform/controllers/convoy_controller.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace omniform::controllers {

void ConvoyStatesFromPoses(const std::vector<Pose>& poses, double d, std::vector<SeparationBearingState>& links) {
  links.resize(poses.size() < 2 ? 0 : poses.size() - 1);
  for (size_t k = 0; k < links.size(); ++k) links[k] = SeparationBearingFromPoses(poses[k], poses[k + 1], d);
}

namespace {

void CheckTargetCount(size_t targets, size_t links) {
  if (targets == 1 || targets == links) return;
  std::ostringstream message;
  message << "ConvoyControl: expected 1 or " << links << " targets (one per link), got " << targets;
  throw std::invalid_argument(message.str());
}

}  // namespace

void ConvoyControlFromPoses(const std::vector<Pose>& poses, const std::vector<SeparationBearingTarget>& desired,
                            const std::optional<VelocityCommand>& leader_velocity, const ControllerGains& gains,
                            std::vector<SeparationBearingState>& links, std::vector<ControlOutput>& outputs,
                            const SingularityParams& singularity) {
  ValidateGains(gains);
  const size_t n_links = poses.size() < 2 ? 0 : poses.size() - 1;
  CheckTargetCount(desired.size(), n_links);
  links.resize(n_links);
  outputs.resize(n_links);
  if (n_links == 0) return;
  VelocityCommand ahead = leader_velocity.value_or(VelocityCommand{});
  double cos_leader = std::cos(poses[0].theta), sin_leader = std::sin(poses[0].theta);
  for (size_t k = 0; k < n_links; ++k) {
    const Pose& leader = poses[k];
    const Pose& follower = poses[k + 1];
    const double cos_follower = std::cos(follower.theta), sin_follower = std::sin(follower.theta);
    const SeparationBearingTarget& target = desired[desired.size() == 1 ? 0 : k];
    const double px = follower.x + gains.d * cos_follower - leader.x;
    const double py = follower.y + gains.d * sin_follower - leader.y;
    const double l = std::sqrt(px * px + py * py);
    // The unit vector O_k → P_{k+1} in the leader's frame gives ψ, in the follower's γ.
    const double ux = px / l, uy = py / l;
    const double cos_psi = ux * cos_leader + uy * sin_leader, sin_psi = uy * cos_leader - ux * sin_leader;
    const double cos_gamma = ux * cos_follower + uy * sin_follower, sin_gamma = uy * cos_follower - ux * sin_follower;
    SeparationBearingState& state = links[k];
    state.separation = l;
    state.bearing = std::atan2(sin_psi, cos_psi);
    state.relative_heading = WrapAngle(leader.theta - follower.theta);
    ControlOutput& out = outputs[k];
    if (!(l >= singularity.min_separation)) {
      const bool invalid = std::isnan(l);
      state.bearing = invalid ? state.bearing : 0.0;  // no direction at l ≈ 0
      out = {invalid ? ControlStatus::kInvalidState : ControlStatus::kSingular, {},
             std::numeric_limits<double>::infinity()};
    } else {
      const double q1 = gains.k1 * (target.separation - l) + ahead.v * cos_psi;
      const double q2 = gains.k2 * WrapAngle(target.bearing - state.bearing) - (ahead.v * sin_psi / l - ahead.omega);
      const VelocityCommand command{cos_gamma * q1 - l * sin_gamma * q2, (sin_gamma * q1 + l * cos_gamma * q2) / gains.d};
      if (std::isfinite(command.v) && std::isfinite(command.omega)) {
        out = {ControlStatus::kOk, command, 1.0};
      } else {
        out = {ControlStatus::kInvalidState, {}, 1.0};
      }
    }
    ahead = out.command;
    cos_leader = cos_follower;
    sin_leader = sin_follower;
  }
}

void ConvoyControl(const std::vector<SeparationBearingState>& links,
                   const std::vector<SeparationBearingTarget>& desired,
                   const std::optional<VelocityCommand>& leader_velocity, const ControllerGains& gains,
                   std::vector<ControlOutput>& outputs, const SingularityParams& singularity) {
  CheckTargetCount(desired.size(), links.size());
  outputs.resize(links.size());
  std::optional<VelocityCommand> ahead = leader_velocity;
  for (size_t k = 0; k < links.size(); ++k) {
    outputs[k] = SeparationBearingControl(links[k], desired[desired.size() == 1 ? 0 : k], ahead, gains, singularity);
    ahead = outputs[k].command;
  }
}

}  // namespace omniform::controllers
