#pragma once
// The `safety` section: the optional barrier-certificate filter between each
// follower's control law and its truck (docs/DESIGN.md "Safety filter";
// omniform/safety/safety_filter.h is the core these values feed, through
// the follower's controller agent). Off by default: a run without the
// section is the paper's.
// Units: metres, seconds (the YAML spells the unit in each key). Keys: configs/README.md.

#include "omniform/config/config_node.h"

namespace omniform::config {

struct SafetyConfig {
  bool enabled = false;
  /// [m] D_s: the least distance from the follower's point P (gains.d ahead
  /// of its centre) to a teammate's centre it perceives, > 0.
  double min_distance = 0.6;
  /// [m] the same to an obstacle's nearest boundary point (R<i>.OBSTACLE), > 0;
  /// absent: min_distance.
  double obstacle_min_distance = 0.6;
  /// [1/s] γ of ḣ ≥ −γ h, > 0. Up to 1 / (4 τ) (τ the truck's
  /// velocity_time_constant) the lagging truck does not overshoot D_s.
  double gamma = 1.0;
};

/// Reads the `safety` map (absent: all defaults, disabled). Throws
/// ConfigError naming the key for a value that is not a number > 0.
SafetyConfig ReadSafetyConfig(const ConfigNode& node);

}  // namespace omniform::config
