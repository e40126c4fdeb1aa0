#include "omniform/config/vision_config.h"

#include <array>
#include <set>
#include <string>

namespace omniform::config {
namespace {

const Range kByte = Range::Closed(0, 255);  // a YUV channel

ColorConfig ReadFloorColor(const ConfigNode& n) {
  ColorConfig c;
  c.name = n.RequiredString("name");
  if (c.name.empty()) n.Fail("name", "expected a non-empty name");
  const auto interval = [&n](const char* key) {
    const std::array<int, 2> value = n.IntArray<2>(key, {0, 255}, kByte);
    if (value[0] > value[1]) {
      n.Fail(key, "expected [min, max] with min <= max, got [" + std::to_string(value[0]) + ", " +
                      std::to_string(value[1]) + "]");
    }
    return value;
  };
  c.y = interval("y");
  c.u = interval("u");
  c.v = interval("v");
  c.yuv = {(c.y[0] + c.y[1]) / 2, (c.u[0] + c.u[1]) / 2, (c.v[0] + c.v[1]) / 2};
  return c;
}

}  // namespace

std::vector<ColorConfig> DefaultFloorColors() {
  // Tiles Y 150 and 120 (U/V 124/132 and 130/126), grout Y 70 (grey), at
  // gains 0.95..1.05 and ±4σ of noise: Y 58..166 (the top bound leaves room
  // for JPEG overshoot). The obstacles' sides (U 120, V 136) lie 4 units of
  // chroma beyond the light tile, in the same direction: on that side the
  // box stops 2 short of them (U >= 122, V <= 134), on the other it leaves
  // the dark tile ±8 for JPEG's 4:2:0 chroma and ringing (U <= 138, V >= 118;
  // the movable objects' U 108..110 and every collar are far outside).
  ColorConfig floor;
  floor.name = "floor";
  floor.y = {58, 172};
  floor.u = {122, 138};
  floor.v = {118, 134};
  floor.yuv = {120, 128, 128};
  return {floor};
}

VisionConfig ReadVisionConfig(const ConfigNode& n) {
  VisionConfig c;
  if (!n.Has("floor_colors")) return c;
  const std::vector<ConfigNode> entries = n.RequiredSequence("floor_colors");
  if (entries.size() > static_cast<std::size_t>(kMaxColors)) {
    n.Fail("floor_colors", "expected 1.." + std::to_string(kMaxColors) + " floor colours (the segmenter's limit), got " +
                               std::to_string(entries.size()));
  }
  c.floor_colors.clear();
  std::set<std::string> names;
  for (const ConfigNode& entry : entries) {
    ColorConfig color = ReadFloorColor(entry);
    if (!names.insert(color.name).second) {
      entry.Fail("name", "expected distinct floor colour names, got \"" + color.name + "\" again");
    }
    c.floor_colors.push_back(std::move(color));
  }
  return c;
}

}  // namespace omniform::config
