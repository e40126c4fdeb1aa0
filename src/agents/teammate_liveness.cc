#include "omniform/agents/teammate_liveness.h"

#include <cstdio>

namespace omniform::agents {

void TeammateLiveness::Heard(int robot, int64_t now_us, bool stopping) {
  Robot& r = robots_[robot];
  if (now_us > r.last_heard_us) r.last_heard_us = now_us;
  r.stopping = stopping;
}

std::optional<double> TeammateLiveness::SilentFor(int robot, int64_t now_us) const {
  const auto it = robots_.find(robot);
  int64_t since = 0;
  if (it != robots_.end()) {
    since = it->second.last_heard_us;
  } else if (params_.lost_if_never_heard && started_us_) {
    since = *started_us_;
  } else {
    return std::nullopt;
  }
  return static_cast<double>(now_us > since ? now_us - since : 0) * 1e-6;
}

bool TeammateLiveness::Lost(int robot, int64_t now_us) const {
  const auto it = robots_.find(robot);
  if (it != robots_.end() && it->second.stopping) return true;
  const std::optional<double> silent = SilentFor(robot, now_us);
  return silent && *silent * 1e6 > static_cast<double>(params_.lost_after_us);
}

std::string TeammateLiveness::Describe(int robot, int64_t now_us) const {
  const std::string name = "R" + std::to_string(robot);
  const auto it = robots_.find(robot);
  if (it != robots_.end() && it->second.stopping) return name + " lost: its process is stopping";
  const std::optional<double> silent = SilentFor(robot, now_us);
  if (!silent) return name + " never heard";
  char text[96];
  std::snprintf(text, sizeof text, "%s %s: no heartbeat for %.1f s", name.c_str(),
                Lost(robot, now_us) ? "lost" : "alive", *silent);
  return text;
}

}  // namespace omniform::agents
