#pragma once
// The `vision` section: settings of the perception cores that a deployment
// tunes to its floor and light — today the floor's appearance, which the
// obstacle detector of §V uses to tell where the floor ends (an obstacle's
// base). Plain values; vision::ObstacleDetectorParamsFromConfig turns them
// into the core's parameters. Keys: configs/README.md ("vision").

#include <vector>

#include "omniform/config/config_node.h"
#include "omniform/config/robot_config.h"

namespace omniform::config {

/// The simulator's floor as the renderer draws it (tiles Y 150 and 120 with
/// chroma within 4 of grey, grout Y 70) under its ±5 % brightness and σ = 2
/// noise, on raw and on JPEG frames: one YUV box, Y [58, 172], U [122, 138],
/// V [118, 134] (2 short of the obstacles' sides, U 120 / V 136, on their
/// side; room for JPEG's chroma errors on the other). The obstacle
/// detector's default (vision::DefaultFloorColors returns this).
std::vector<ColorConfig> DefaultFloorColors();

struct VisionConfig {
  /// 1..kMaxColors YUV boxes (as `colors`, without a paint colour): a pixel
  /// in any of them is floor.
  std::vector<ColorConfig> floor_colors = DefaultFloorColors();
};

/// Reads the `vision` map (absent: all defaults). Throws ConfigError for an
/// unknown, mistyped or out-of-range key: an interval outside [0, 255] or
/// with min > max, no entry or more than kMaxColors, a duplicate name.
VisionConfig ReadVisionConfig(const ConfigNode& node);

}  // namespace omniform::config
