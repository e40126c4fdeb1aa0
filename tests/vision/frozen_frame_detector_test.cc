// A frozen link (the previous picture again under a new stamp) told from a
// live camera by its pixels, and rejected by the robot's perception.
#include "omniform/vision/frozen_frame_detector.h"

#include <gtest/gtest.h>

#include <vector>

#include "omniform/vision/frame_perception.h"
#include "vision/rendered_scene_util.h"

namespace omniform::vision {
namespace {

ImageView View(const std::vector<std::uint8_t>& bytes) {
  return {bytes.data(), bytes.size(), static_cast<int>(bytes.size() / 2), 1, PixelFormat::kYuyv};
}

// The hash reads 128 bytes a step on 32 lanes, then the tail 8 and 1 at a
// time: a change of any one byte, in the stripes or in the tail, changes it.
TEST(FrozenFrameDetector, EveryByteReachesTheHash) {
  std::vector<std::uint8_t> bytes(3 * 128 + 8 * 3 + 5);
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>(i * 37);
  const std::uint64_t hash = FrozenFrameDetector::PixelHash(bytes.data(), bytes.size());
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    std::vector<std::uint8_t> changed = bytes;
    changed[i] ^= 1;
    EXPECT_NE(FrozenFrameDetector::PixelHash(changed.data(), changed.size()), hash) << "byte " << i;
  }
}

TEST(FrozenFrameDetector, TheSameBytesTwiceAreFrozenAndOneByteOffIsNot) {
  FrozenFrameDetector detector;
  std::vector<std::uint8_t> a(640 * 480 * 2, 16), b = a;
  b[614399] = 17;  // the last byte only
  EXPECT_FALSE(detector.Check(View(a)).frozen()) << "nothing before the first frame";
  EXPECT_TRUE(detector.Check(View(a)).frozen());
  EXPECT_TRUE(detector.Check(View(a)).frozen()) << "still frozen the third time";
  EXPECT_FALSE(detector.Check(View(b)).frozen());
  EXPECT_FALSE(detector.Check(View(a)).frozen()) << "compared with the frame just before, not any earlier one";
  detector.Reset();
  EXPECT_FALSE(detector.Check(View(a)).frozen());
  EXPECT_FALSE(detector.Check(ImageView{}).frozen());
  EXPECT_TRUE(detector.Check(View(a)).frozen()) << "an empty view is not remembered";
  EXPECT_NE(FrozenFrameDetector::PixelHash(a.data(), a.size()), FrozenFrameDetector::PixelHash(b.data(), b.size()));
  EXPECT_NE(FrozenFrameDetector::PixelHash(a.data(), a.size()), FrozenFrameDetector::PixelHash(a.data(), a.size() - 2));
}

// The perception of robot 1: its frames of two ticks accepted (a positive
// control: the renderer's noise makes consecutive frames differ), the
// second one again rejected as corrupt, the next tick's accepted.
TEST(FrozenFrameDetector, ThePerceptionRejectsARepeatedFrame) {
  const config::ScenarioConfig scenario = testing::Scenario({{0.0, 0.0, 0.0}, {1.0, 0.3, 0.0}});
  sim::SimWorld world(scenario);
  sim::OmniRenderer renderer(scenario);
  FramePerception perception(scenario, 1);
  FrameCounters counters;
  std::vector<omniform_msgs::frame_t> frames;
  for (int64_t tick = 0; frames.size() < 3; ++tick) {
    omniform_msgs::frame_t frame;
    if (renderer.Render(1, world, tick, &frame).corruption != sim::Corruption::kNone) continue;
    frame.tick = tick;
    frames.push_back(frame);
  }
  EXPECT_TRUE(perception.Perceive(frames[0], FramePerception::Pixels::kBorrowed, counters)->accepted());
  EXPECT_TRUE(perception.Perceive(frames[1], FramePerception::Pixels::kBorrowed, counters)->accepted());
  omniform_msgs::frame_t frozen = frames[1];
  frozen.tick = frames[1].tick + 1;
  EXPECT_EQ(perception.Perceive(frozen, FramePerception::Pixels::kBorrowed, counters)->verdict, FrameVerdict::kCorrupt);
  EXPECT_TRUE(perception.Perceive(frames[2], FramePerception::Pixels::kBorrowed, counters)->accepted());
}

}  // namespace
}  // namespace omniform::vision
