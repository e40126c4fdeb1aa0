#pragma once
// What a follower runs: one controller of its palette U_j (paper §IV-A), or a
// reactive behaviour, with the leaders it uses.

#include <string>
#include <vector>

#include "omniform/config/formation_config.h"

namespace omniform::formation {

enum class FollowerMode {
  kSeparationBearing,     ///< SB_ijC, eqs. 2–3: one leader
  kSeparationSeparation,  ///< S_ij S_kj C, eqs. 20–21: two leaders
  kDilation,              ///< R_j's part of SB_12 B_123, eqs. 15–16: bearings to two leaders
  kSeparationObstacle,    ///< SD_oC, eqs. 12–13: one leader and the nearest obstacle
  kAutonomousNavigation,  ///< no leader within r2 (§IV-A)
  kCollisionRecovery,     ///< back off and turn (§I, Fig. 1)
};

struct ControllerChoice {
  FollowerMode mode = FollowerMode::kAutonomousNavigation;
  int leader = 0;         ///< i, for the one- and two-leader modes
  int second_leader = 0;  ///< k > i, for the two-leader modes
  int follower = 0;       ///< j

  bool operator==(const ControllerChoice& other) const {
    return mode == other.mode && leader == other.leader && second_leader == other.second_leader &&
           follower == other.follower;
  }
  bool operator!=(const ControllerChoice& other) const { return !(*this == other); }
  int LeaderCount() const;
};

/// The paper's name: "SB13C", "S13S23C", "B13B23C", "SD13oC", "AutonNavig",
/// "CollisionRecovery"; used as the mode's name on R<j>.MODE.
std::string ToString(const ControllerChoice& choice);

/// What the control graph H asks of R_j: its incoming edges' controller and
/// leaders. Precondition: 2 <= follower, H has R_j's incoming edges.
ControllerChoice ChoiceFromEdges(int follower, config::EdgeController controller,
                                 const std::vector<int>& leaders);

/// The palette U_j of R_j in a team numbered 1..n (§IV-A): SB_ijC for every
/// i < j, and S_ij S_kj C and the dilation bearings B_ij B_kj for every pair
/// i < k < j. U_2 = {SB12C}; U_3 = {SB13C, SB23C, S13S23C, B13B23C}. SD_oC
/// and the reactive behaviours are entered by the obstacle and visibility
/// rules, not chosen from U_j. Empty for R_1.
std::vector<ControllerChoice> ControllerPalette(int follower);

}  // namespace omniform::formation
