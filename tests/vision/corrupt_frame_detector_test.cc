// Corrupt-frame rejection on frames the simulator's renderer draws with its
// noise and its analog-link corruptions, robots driving between frames.
#include "omniform/vision/corrupt_frame_detector.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "omniform/vision/frame_decoder.h"
#include "vision/rendered_scene_util.h"

namespace omniform::vision {
namespace {

using testing::Scenario;

using testing::Tally;

// The bounds: >= 95 % of corrupted frames rejected, <= 2 % of clean
// ones, each measured on >= 200 frames. The renderer's default options
// (noise, ±5 % brightness); corruption_fraction raised from 0.175 to 0.5 so
// that both kinds reach 200 in fewer frames (the kinds and their severity
// do not depend on it). Three robots drive circles, an obstacle and the
// teammates in view; every robot's frame of every tick is judged.
TEST(CorruptFrameDetector, RejectsCorruptedFramesAndKeepsCleanOnes) {
  const CorruptFrameDetector detector(Scenario({{0.0, 0.0, 0.0}}).robots[0].camera);
  ASSERT_TRUE(detector.HasReference());
  FrameDecoder decoder(640, 480);
  testing::RejectionTallies tallies;
  Tally dropped;
  const bool enough = testing::DriveCorruptFrameScenes(
      [&](int, const omniform_msgs::frame_t& frame, sim::Corruption kind) {
        ImageView view;
        const FrameStatus status = decoder.Decode(frame, &view);
        if (kind == sim::Corruption::kDropped) {
          ++dropped.frames;
          dropped.rejected += status != FrameStatus::kOk;
          return;
        }
        EXPECT_EQ(status, FrameStatus::kOk);
        if (status == FrameStatus::kOk) tallies.Add(kind, detector.Check(view).rejected());
      },
      [&] { return tallies.Enough(200); });
  ASSERT_TRUE(enough) << "not enough frames of each kind";
  const Tally& clean = tallies.clean;
  const Tally& corrupted = tallies.corrupted;
  const auto& by_kind = tallies.by_kind;
  EXPECT_GE(corrupted.rate(), 0.95);
  EXPECT_LE(clean.rate(), 0.02);
  EXPECT_EQ(dropped.rejected, dropped.frames) << "a dropped frame has no bytes";
  std::printf("[ figures  ] corrupted rejected %d/%d (%.1f %%), clean rejected %d/%d (%.1f %%), dropped %d/%d\n",
              corrupted.rejected, corrupted.frames, 100 * corrupted.rate(), clean.rejected, clean.frames,
              100 * clean.rate(), dropped.rejected, dropped.frames);
  for (const auto& [kind, tally] : by_kind) {
    std::printf("[ figures  ]   %-15s %d/%d rejected\n", sim::ToString(kind).c_str(), tally.rejected, tally.frames);
    if (kind != sim::Corruption::kNone) {
      EXPECT_GE(tally.rate(), 0.95) << sim::ToString(kind);
    }
  }
}

TEST(CorruptFrameDetector, MalformedFramesAreRejectedAsSuch) {
  const CorruptFrameDetector detector(config::CameraParams{});
  std::vector<std::uint8_t> small(320 * 240 * 2, 16);
  EXPECT_EQ(detector.Check({small.data(), small.size(), 320, 240, PixelFormat::kYuyv}).problem, FrameProblem::kMalformed);
  EXPECT_EQ(detector.Check({small.data(), small.size(), 640, 480, PixelFormat::kYuyv}).problem, FrameProblem::kMalformed);
  EXPECT_EQ(detector.Check({nullptr, 0, 640, 480, PixelFormat::kYuyv}).problem, FrameProblem::kMalformed);
  // All black passes (nothing outside the mirror), all white does not.
  std::vector<std::uint8_t> frame(640 * 480 * 2);
  for (std::size_t i = 0; i < frame.size(); i += 2) {
    frame[i] = 16;
    frame[i + 1] = 128;
  }
  EXPECT_FALSE(detector.Check({frame.data(), frame.size(), 640, 480, PixelFormat::kYuyv}).rejected());
  for (std::size_t i = 0; i < frame.size(); i += 2) frame[i] = 235;
  const FrameCheck white = detector.Check({frame.data(), frame.size(), 640, 480, PixelFormat::kYuyv});
  EXPECT_EQ(white.problem, FrameProblem::kPictureOutsideMirror);
  EXPECT_EQ(white.picture_pixels, white.band_pixels);
}

TEST(CorruptFrameDetector, ACircleThatFillsTheFrameLeavesNoReference) {
  config::CameraParams camera;
  camera.fx = camera.fy = 600.0;  // the image circle far larger than the frame
  const CorruptFrameDetector detector(camera);
  EXPECT_FALSE(detector.HasReference());
  std::vector<std::uint8_t> frame(640 * 480 * 2, 200);
  EXPECT_FALSE(detector.Check({frame.data(), frame.size(), 640, 480, PixelFormat::kYuyv}).rejected());
}

TEST(CorruptFrameDetector, RefusesBadParameters) {
  CorruptFrameParams params;
  params.max_picture_fraction = 1.0;
  EXPECT_THROW({ CorruptFrameDetector d(config::CameraParams{}, params); }, std::invalid_argument);
}

}  // namespace
}  // namespace omniform::vision
