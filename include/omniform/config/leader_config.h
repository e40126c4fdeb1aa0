#pragma once
// The lead robot's reference g(t): a path of segments, or the reactive explorer.
// Units: metres, seconds, radians, kilograms (the YAML spells the unit in
// each key; angles there are in degrees). Keys: configs/README.md.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "omniform/config/config_node.h"

namespace omniform::config {

enum class SegmentType { kLine, kArc, kCircle, kSinusoid };

/// One piece of the lead robot's reference g(t), followed at `speed`.
/// Fields that a type does not use keep their defaults.
struct SegmentConfig {
  SegmentType type = SegmentType::kLine;
  double speed = 0.3;       ///< [m/s] > 0
  double length = 0.0;      ///< [m] line, sinusoid: distance along the axis
  double radius = 0.0;      ///< [m] arc, circle
  double angle = 0.0;       ///< [rad] arc: signed turn, > 0 counter-clockwise
  double duration = 0.0;    ///< [s] circle: time on it
  bool clockwise = false;   ///< circle
  double amplitude = 0.0;   ///< [m] sinusoid: lateral amplitude
  double wavelength = 0.0;  ///< [m] sinusoid
};

enum class LeaderMode {
  kPath,      ///< follow `segments`, then hold the last pose (v = 0)
  kExplorer,  ///< reactive obstacle avoider of §VI-B.3
};

struct ExplorerParams {
  double speed = 0.3;               ///< [m/s]
  double avoid_distance = 1.0;      ///< [m] obstacles nearer than this steer the leader
  double max_turn_rate = 0.5;       ///< [rad/s]
};

struct LeaderConfig {
  LeaderMode mode = LeaderMode::kPath;
  std::vector<SegmentConfig> segments;  ///< kPath: at least one
  ExplorerParams explorer;              ///< kExplorer
};

/// Reads the `leader` map.
LeaderConfig ReadLeaderConfig(const ConfigNode& node);
const EnumNames<SegmentType>& SegmentTypeNames();  ///< line, arc, circle, sinusoid
const EnumNames<LeaderMode>& LeaderModeNames();    ///< path, explorer
std::string ToString(SegmentType type);
std::string ToString(LeaderMode mode);

}  // namespace omniform::config
