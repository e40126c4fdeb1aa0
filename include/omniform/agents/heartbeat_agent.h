// HeartbeatAgent: says, every period (0.5 s by default; nodes use
// run.heartbeat_period_s), that a process is alive.
//
// @system HeartbeatAgent
// @output R<robot>.HEARTBEAT (heartbeat_t), or SIM.HEARTBEAT for robot 0
// @endsystem
//
// Liveness is a wall-time notion (a paused simulation is not a dead robot),
// so the period runs on `timer_clock`, usually a WallClock; `utime` is the
// run's clock, as on every message.
#pragma once

#include <cstdint>
#include <string>

#include "omniform/agents/live_object.h"

namespace omniform::agents {

class HeartbeatAgent final : public LiveObject {
 public:
  static constexpr int64_t kDefaultPeriodUs = 500000;

  HeartbeatAgent(Bus& bus, Clock& timer_clock, const Clock& run_clock, int robot,
                 std::string process, int64_t period_us = kDefaultPeriodUs);
  ~HeartbeatAgent() override;

  int64_t sent() const { return seq_.load(); }

 private:
  void OnStart() override;
  void OnStop() override;
  void Beat(int8_t state);

  const Clock& run_clock_;
  int robot_;
  std::string process_;
  std::string channel_;
  std::atomic<int64_t> seq_{0};
};

}  // namespace omniform::agents
