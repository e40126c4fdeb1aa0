#include "omniform/formation/controller_choice.h"

#include <stdexcept>

namespace omniform::formation {

int ControllerChoice::LeaderCount() const {
  switch (mode) {
    case FollowerMode::kSeparationBearing:
    case FollowerMode::kSeparationObstacle: return 1;
    case FollowerMode::kSeparationSeparation:
    case FollowerMode::kDilation: return 2;
    default: return 0;
  }
}

std::string ToString(const ControllerChoice& c) {
  const std::string i = std::to_string(c.leader);
  const std::string k = std::to_string(c.second_leader);
  const std::string j = std::to_string(c.follower);
  switch (c.mode) {
    case FollowerMode::kSeparationBearing: return "SB" + i + j + "C";
    case FollowerMode::kSeparationSeparation: return "S" + i + j + "S" + k + j + "C";
    case FollowerMode::kDilation: return "B" + i + j + "B" + k + j + "C";
    case FollowerMode::kSeparationObstacle: return "SD" + i + j + "oC";
    case FollowerMode::kAutonomousNavigation: return "AutonNavig";
    case FollowerMode::kCollisionRecovery: return "CollisionRecovery";
  }
  return "invalid";
}

ControllerChoice ChoiceFromEdges(int follower, config::EdgeController controller,
                                 const std::vector<int>& leaders) {
  ControllerChoice choice;
  choice.follower = follower;
  switch (controller) {
    case config::EdgeController::kSeparationBearing: choice.mode = FollowerMode::kSeparationBearing; break;
    case config::EdgeController::kSeparationSeparation: choice.mode = FollowerMode::kSeparationSeparation; break;
    case config::EdgeController::kDilation: choice.mode = FollowerMode::kDilation; break;
    case config::EdgeController::kSeparationObstacle: choice.mode = FollowerMode::kSeparationObstacle; break;
  }
  if (static_cast<int>(leaders.size()) != choice.LeaderCount()) {
    throw std::invalid_argument("robot " + std::to_string(follower) + ": " + config::ToString(controller) +
                                " takes " + std::to_string(choice.LeaderCount()) + " leaders, got " +
                                std::to_string(leaders.size()));
  }
  choice.leader = leaders.front();
  if (leaders.size() == 2) choice.second_leader = leaders.back();
  return choice;
}

std::vector<ControllerChoice> ControllerPalette(int follower) {
  std::vector<ControllerChoice> palette;
  for (int i = 1; i < follower; ++i) {
    palette.push_back({FollowerMode::kSeparationBearing, i, 0, follower});
  }
  for (int i = 1; i < follower; ++i) {
    for (int k = i + 1; k < follower; ++k) {
      palette.push_back({FollowerMode::kSeparationSeparation, i, k, follower});
      palette.push_back({FollowerMode::kDilation, i, k, follower});
    }
  }
  return palette;
}

}  // namespace omniform::formation
