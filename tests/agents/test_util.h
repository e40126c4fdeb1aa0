// Small helpers shared by the runtime tests.
#pragma once

#include <chrono>
#include <functional>
#include <thread>

#include "omniform/agents/bus.h"
#include "omniform/messages/messages.h"

namespace omniform::testing {

/// Polls `done` every millisecond for up to `timeout_s`; true if it became true.
inline bool WaitFor(const std::function<bool()>& done, double timeout_s = 10.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

/// Publishes SIM.CLOCK; the bus advances the run clock before any later message.
inline void PublishClock(agents::Bus& bus, int64_t utime, int64_t tick) {
  omniform_msgs::sim_clock_t clock{};
  clock.utime = utime;
  clock.tick = tick;
  clock.real_time_factor = 1.0;
  clock.running = true;
  bus.Publish(messages::kSimClockChannel, clock);
}

/// A command message that carries `seq` (and a speed derived from it).
inline omniform_msgs::command_t Command(int64_t seq) {
  omniform_msgs::command_t c{};
  c.robot = 2;
  c.seq = seq;
  c.v = 0.1 * static_cast<double>(seq);
  return c;
}

}  // namespace omniform::testing
