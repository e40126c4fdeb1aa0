#include "omniform/config/leader_config.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace omniform::config {
namespace {

SegmentConfig ReadSegment(const ConfigNode& n) {
  SegmentConfig s;
  s.type = n.RequiredEnum("type", SegmentTypeNames());
  s.speed = n.RequiredDouble("speed_mps", Range::Positive());
  switch (s.type) {
    case SegmentType::kLine:
      s.length = n.RequiredDouble("length_m", Range::Positive());
      break;
    case SegmentType::kArc:
      s.radius = n.RequiredDouble("radius_m", Range::Positive());
      s.angle = n.RequiredAngle("angle_deg", Range::Closed(-3600, 3600));
      if (s.angle == 0.0) n.Fail("angle_deg", "expected a non-zero turn, got 0");
      break;
    case SegmentType::kCircle:
      s.radius = n.RequiredDouble("radius_m", Range::Positive());
      s.duration = n.RequiredDouble("duration_s", Range::Positive());
      s.clockwise = n.Bool("clockwise", s.clockwise);
      break;
    case SegmentType::kSinusoid:
      s.amplitude = n.RequiredDouble("amplitude_m", Range::NonNegative());
      s.wavelength = n.RequiredDouble("wavelength_m", Range::Positive());
      s.length = n.RequiredDouble("length_m", Range::Positive());
      break;
  }
  return s;
}

}  // namespace

const EnumNames<SegmentType>& SegmentTypeNames() {
  static const EnumNames<SegmentType> kNames = {{"line", SegmentType::kLine},
                                                {"arc", SegmentType::kArc},
                                                {"circle", SegmentType::kCircle},
                                                {"sinusoid", SegmentType::kSinusoid}};
  return kNames;
}
const EnumNames<LeaderMode>& LeaderModeNames() {
  static const EnumNames<LeaderMode> kNames = {{"path", LeaderMode::kPath},
                                               {"explorer", LeaderMode::kExplorer}};
  return kNames;
}

LeaderConfig ReadLeaderConfig(const ConfigNode& n) {
  LeaderConfig l;
  l.mode = n.Enum("mode", l.mode, LeaderModeNames());
  if (l.mode == LeaderMode::kPath) {
    for (const ConfigNode& segment : n.RequiredSequence("segments")) {
      l.segments.push_back(ReadSegment(segment));
    }
  } else {
    const ConfigNode e = n.Map("explorer");
    l.explorer.speed = e.Double("speed_mps", l.explorer.speed, Range::Positive());
    l.explorer.avoid_distance =
        e.Double("avoid_distance_m", l.explorer.avoid_distance, Range::Positive());
    l.explorer.max_turn_rate =
        e.Angle("max_turn_rate_deg_s", l.explorer.max_turn_rate, Range::Positive());
  }
  return l;
}

std::string ToString(SegmentType type) { return EnumName(type, SegmentTypeNames()); }
std::string ToString(LeaderMode mode) { return EnumName(mode, LeaderModeNames()); }

}  // namespace omniform::config
