#include "omniform/config/safety_config.h"

namespace omniform::config {

SafetyConfig ReadSafetyConfig(const ConfigNode& n) {
  SafetyConfig c;
  c.enabled = n.Bool("enabled", c.enabled);
  c.min_distance = n.Double("min_distance_m", c.min_distance, Range::Positive());
  c.obstacle_min_distance = n.Double("obstacle_min_distance_m", c.min_distance, Range::Positive());
  c.gamma = n.Double("gamma", c.gamma, Range::Positive());
  return c;
}

}  // namespace omniform::config
