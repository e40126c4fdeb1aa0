#pragma once
// A live object that remembers what the perception agents published for
// robot 1 (R1.DETECTIONS, R1.OBSTACLE), for the agents' wiring tests.
#include <mutex>
#include <vector>

#include "omniform/agents/bus.h"
#include "omniform/agents/clock.h"
#include "omniform/agents/live_object.h"
#include "omniform/messages/messages.h"

namespace omniform::vision::testing {

// Remembers what the agents published for robot 1.
class Collector final : public agents::LiveObject {
 public:
  Collector(agents::Bus& bus, agents::Clock& clock) : LiveObject("collector", bus, clock) {
    Subscribe<omniform_msgs::detections_t>("R1.DETECTIONS", [this](const omniform_msgs::detections_t& m) {
      std::lock_guard lock(mutex_);
      detections_.push_back(m);
    });
    Subscribe<omniform_msgs::obstacle_t>("R1.OBSTACLE", [this](const omniform_msgs::obstacle_t& m) {
      std::lock_guard lock(mutex_);
      obstacles_.push_back(m);
    });
  }
  ~Collector() override { Stop(); }
  std::vector<omniform_msgs::detections_t> detections() {
    std::lock_guard lock(mutex_);
    return detections_;
  }
  std::vector<omniform_msgs::obstacle_t> obstacles() {
    std::lock_guard lock(mutex_);
    return obstacles_;
  }

 private:
  std::mutex mutex_;
  std::vector<omniform_msgs::detections_t> detections_;
  std::vector<omniform_msgs::obstacle_t> obstacles_;
};

}  // namespace omniform::vision::testing
