#include "omniform/nodes/run_watchers.h"

#include "omniform/agents/process.h"
#include "omniform/messages/messages.h"

namespace omniform::nodes {

SimulationEndWatcher::SimulationEndWatcher(agents::Bus& bus, agents::Clock& clock)
    : LiveObject("simulation_end_watcher", bus, clock) {
  Subscribe<omniform_msgs::sim_clock_t>(messages::kSimClockChannel, [](const omniform_msgs::sim_clock_t& tick) {
    if (!tick.running) agents::RequestExit(0, "simulation finished");
  });
}

SimulationEndWatcher::~SimulationEndWatcher() { Stop(); }

ModeSwitchCounter::ModeSwitchCounter(agents::Bus& bus, agents::Clock& clock, int robot_count)
    : LiveObject("mode_switch_counter", bus, clock) {
  for (int robot = 1; robot <= robot_count; ++robot) {
    Subscribe<omniform_msgs::mode_t>(messages::RobotChannel(robot, messages::kMode),
                                     [this, robot](const omniform_msgs::mode_t&) {
                                       if (!seen_.insert(robot).second) switches_.fetch_add(1);
                                     });
  }
}

ModeSwitchCounter::~ModeSwitchCounter() { Stop(); }

TeamPresence::TeamPresence(agents::Bus& bus, agents::Clock& clock, int robot_count)
    : LiveObject("team_presence", bus, clock), robot_count_(robot_count) {
  for (int robot = 1; robot <= robot_count; ++robot) {
    Subscribe<omniform_msgs::heartbeat_t>(messages::RobotChannel(robot, messages::kHeartbeat),
                                          [this, robot](const omniform_msgs::heartbeat_t&) {
                                            std::lock_guard lock(mutex_);
                                            heard_.insert(robot);
                                          });
  }
}

TeamPresence::~TeamPresence() { Stop(); }

std::set<int> TeamPresence::Missing() const {
  std::lock_guard lock(mutex_);
  std::set<int> missing;
  for (int robot = 1; robot <= robot_count_; ++robot) {
    if (heard_.count(robot) == 0) missing.insert(robot);
  }
  return missing;
}

}  // namespace omniform::nodes
