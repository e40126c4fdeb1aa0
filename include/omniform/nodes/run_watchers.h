#pragma once
// Two small live objects for the processes of a distributed run (DESIGN.md
// "Processes and data flow", udpm://):
//
// @system SimulationEndWatcher (in formation_node)
// @input  SIM.CLOCK (sim_clock_t)  running = false once, when the simulator ends the run
// @endsystem
// Asks the process to exit (agents::RequestExit(0, "simulation finished")),
// so that a node started against formation_sim ends with it.
//
// @system TeamPresence (in formation_sim)
// @input  R<i>.HEARTBEAT (heartbeat_t), i = 1..n
// @endsystem
// Tells which robots' nodes have said they are alive, so that the simulator
// can wait for every node before publishing tick 0 (a frame published before
// a node subscribed would be lost, and in lockstep cost a deadline).

#include <atomic>
#include <cstdint>
#include <mutex>
#include <set>

#include "omniform/agents/live_object.h"

namespace omniform::nodes {

class SimulationEndWatcher final : public agents::LiveObject {
 public:
  SimulationEndWatcher(agents::Bus& bus, agents::Clock& clock);
  ~SimulationEndWatcher() override;
};

// @system ModeSwitchCounter (in formation_sim's progress line)
// @input  R<i>.MODE (mode_t), i = 1..n
// @endsystem
// Counts mode switches: every MODE message but each robot's first (its
// initial mode).
class ModeSwitchCounter final : public agents::LiveObject {
 public:
  ModeSwitchCounter(agents::Bus& bus, agents::Clock& clock, int robot_count);
  ~ModeSwitchCounter() override;
  uint64_t switches() const { return switches_.load(); }

 private:
  std::set<int> seen_;  // robots whose initial mode came (this object's thread only)
  std::atomic<uint64_t> switches_{0};
};

class TeamPresence final : public agents::LiveObject {
 public:
  TeamPresence(agents::Bus& bus, agents::Clock& clock, int robot_count);
  ~TeamPresence() override;

  /// The robots 1..n not heard yet (empty: every node is up). Thread-safe.
  std::set<int> Missing() const;

 private:
  int robot_count_;
  mutable std::mutex mutex_;
  std::set<int> heard_;
};

}  // namespace omniform::nodes
