// Corrupt-frame rejection on frames the simulator's renderer draws with its
// noise and its analog-link corruptions, robots driving between frames.
#include "omniform/vision/corrupt_frame_detector.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <map>
#include <random>
#include <string>

#include "omniform/vision/frame_decoder.h"
#include "omniform/vision/frozen_frame_detector.h"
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

// Damage the renderer does not make, done to its clean frames (seeded): how
// much of it the perception's checks — FrameDecoder, then FrozenFrameDetector
// and CorruptFrameDetector, in FramePerception's order — reject.
enum class Damage { kTruncatedJpeg, kLineShifts, kSaltNoise, kFrozen };

std::string DamageName(Damage damage) {
  switch (damage) {
    case Damage::kTruncatedJpeg: return "truncated JPEG";
    case Damage::kLineShifts: return "line shifts";
    case Damage::kSaltNoise: return "salt noise";
    case Damage::kFrozen: return "frozen frame";
  }
  return "?";
}

// As formation_sim's EncodeJpeg: YUYV -> BGR (OpenCV's BT.601) -> JPEG, quality 90.
omniform_msgs::frame_t ToJpeg(const omniform_msgs::frame_t& yuyv) {
  omniform_msgs::frame_t jpeg = yuyv;
  const cv::Mat packed(yuyv.height, yuyv.width, CV_8UC2, const_cast<std::uint8_t*>(yuyv.data.data()));
  cv::Mat bgr;
  cv::cvtColor(packed, bgr, cv::COLOR_YUV2BGR_YUYV);
  cv::imencode(".jpg", bgr, jpeg.data, {cv::IMWRITE_JPEG_QUALITY, 90});
  jpeg.size = static_cast<int32_t>(jpeg.data.size());
  jpeg.format = omniform_msgs::frame_t::FORMAT_JPEG;
  return jpeg;
}

// The damaged copy of `frame` (YUYV; `previous` is the frame before it, of the
// same robot).
omniform_msgs::frame_t Damaged(Damage damage, const omniform_msgs::frame_t& frame, const omniform_msgs::frame_t& previous,
                               std::mt19937& rng) {
  const auto uniform = [&rng](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  omniform_msgs::frame_t out = frame;
  const int width = frame.width, height = frame.height;
  switch (damage) {
    case Damage::kTruncatedJpeg: {
      // The link lost the datagram's tail: 5 to 95 % of the bytes kept.
      out = ToJpeg(frame);
      const auto kept = static_cast<std::size_t>(static_cast<double>(out.data.size()) * uniform(5, 95) / 100.0);
      out.data.resize(kept);
      out.size = static_cast<int32_t>(kept);
      break;
    }
    case Damage::kLineShifts: {
      // Horizontal sync lost for a few lines: 1 to 3 bursts of 2 to 8 rows,
      // each burst shifted sideways by 8 to 40 px (even: whole YUYV pairs),
      // the uncovered end blanked to black.
      const int bursts = uniform(1, 3);
      for (int b = 0; b < bursts; ++b) {
        const int rows = uniform(2, 8), first = uniform(0, height - rows);
        const int shift = 2 * uniform(4, 20) * (uniform(0, 1) == 0 ? 1 : -1);
        for (int r = first; r < first + rows; ++r) {
          std::uint8_t* row = out.data.data() + static_cast<std::size_t>(r) * 2 * static_cast<std::size_t>(width);
          const std::vector<std::uint8_t> line(row, row + 2 * width);
          for (int x = 0; x < width; ++x) {
            const int from = x - shift;
            const bool inside = from >= 0 && from < width;
            row[2 * x] = inside ? line[static_cast<std::size_t>(2 * from)] : 16;
            row[2 * x + 1] = inside ? line[static_cast<std::size_t>(2 * from + 1)] : 128;
          }
        }
      }
      break;
    }
    case Damage::kSaltNoise: {
      // White specks (Y = 235) on 0.5 to 3 % of the pixels, chroma left.
      const double density = uniform(5, 30) / 1000.0;
      std::bernoulli_distribution salt(density);
      for (int i = 0; i < width * height; ++i) {
        if (salt(rng)) out.data[static_cast<std::size_t>(2 * i)] = 235;
      }
      break;
    }
    case Damage::kFrozen:
      // The grabber delivered the previous picture again, under this frame's stamp.
      out.data = previous.data;
      break;
  }
  return out;
}

TEST(CorruptFrameDetector, ScoredOnDamageTheRendererDoesNotMake) {
  const CorruptFrameDetector detector(Scenario({{0.0, 0.0, 0.0}}).robots[0].camera);
  constexpr int kFramesPerKind = 200;
  const Damage kinds[] = {Damage::kTruncatedJpeg, Damage::kLineShifts, Damage::kSaltNoise, Damage::kFrozen};
  std::map<Damage, Tally> damaged;
  Tally clean;
  std::mt19937 rng(5);
  std::map<int, omniform_msgs::frame_t> previous;  // by robot: its last clean frame
  std::map<int, FrameDecoder> decoders;
  std::map<int, FrozenFrameDetector> frozen;  // the perception's of each robot (it sees that robot's frames only)
  int next_kind = 0;
  const bool enough = testing::DriveCorruptFrameScenes(
      [&](int robot, const omniform_msgs::frame_t& frame, sim::Corruption kind) {
        if (kind != sim::Corruption::kNone) return;
        FrameDecoder& decoder = decoders.try_emplace(robot, 640, 480).first->second;
        FrozenFrameDetector& frozen_detector = frozen[robot];
        const auto rejected = [&](const omniform_msgs::frame_t& f) {
          ImageView view;
          if (decoder.Decode(f, &view) != FrameStatus::kOk) return true;
          const bool repeated = frozen_detector.Check(view).frozen();
          return detector.Check(view).rejected() || repeated;
        };
        if (previous.count(robot) != 0) {
          // A damaged copy, then the clean frame itself: both in the order a link would deliver them.
          const Damage damage = kinds[next_kind++ % 4];
          Tally& tally = damaged[damage];
          ++tally.frames;
          tally.rejected += rejected(Damaged(damage, frame, previous.at(robot), rng));
        }
        ++clean.frames;
        clean.rejected += rejected(frame);
        previous[robot] = frame;
      },
      [&] {
        for (const Damage d : kinds) {
          if (damaged[d].frames < kFramesPerKind) return false;
        }
        return true;
      },
      2000);
  ASSERT_TRUE(enough) << "not enough clean frames to damage";
  std::printf("[ figures  ] clean rejected %d/%d (%.1f %%)\n", clean.rejected, clean.frames, 100 * clean.rate());
  for (const Damage d : kinds) {
    std::printf("[ figures  ]   %-15s %d/%d rejected (%.1f %%)\n", DamageName(d).c_str(), damaged[d].rejected,
                damaged[d].frames, 100 * damaged[d].rate());
  }
  // Clean frames between the damaged ones: the same bound as above.
  EXPECT_LE(clean.rate(), 0.02);
  // Every truncated JPEG lacks its end-of-image marker; every frozen frame
  // repeats its predecessor to the byte.
  EXPECT_EQ(damaged[Damage::kTruncatedJpeg].rejected, damaged[Damage::kTruncatedJpeg].frames);
  EXPECT_EQ(damaged[Damage::kFrozen].rejected, damaged[Damage::kFrozen].frames);
  // Line shifts: measured 99 %; a burst of few rows shifted by 8–10 px near
  // the circle's top or bottom, where the rim's picture is dark, can stay
  // under max_row_run_px.
  EXPECT_GE(damaged[Damage::kLineShifts].rate(), 0.95);
  // Salt noise: measured 97.5 %; the sparsest (0.5 % of the pixels, the
  // band's max_picture_fraction) is not told from a clean frame's band.
  EXPECT_GE(damaged[Damage::kSaltNoise].rate(), 0.90);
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

// The band is read 16 pairs at a time and a black block skipped: the
// counts must be those of reading it pixel by pixel, for runs that start,
// end or lie across a block's edge, and for a chroma sum of 256 when
// black_chroma_max is 255 (which the vector test cannot tell from 255).
// Row 0's first 100 pixels lie far outside the image circle (radius 257 px
// round (320, 240)), so they are in the band.
TEST(CorruptFrameDetector, CountsPictureAndRunsAsAPixelByPixelReading) {
  config::CameraParams camera;
  std::vector<std::uint8_t> black(640 * 480 * 2);
  for (std::size_t i = 0; i < black.size(); i += 2) {
    black[i] = 16;
    black[i + 1] = 128;
  }
  struct Case {
    int first, length;  // a run of bright pixels in row 0
  };
  for (const Case& c : {Case{0, 1}, Case{30, 2}, Case{31, 1}, Case{29, 5}, Case{32, 32}, Case{60, 7}, Case{33, 64}}) {
    std::vector<std::uint8_t> frame = black;
    for (int x = c.first; x < c.first + c.length; ++x) frame[2 * static_cast<std::size_t>(x)] = 200;
    const FrameCheck check = CorruptFrameDetector(camera).Check({frame.data(), frame.size(), 640, 480, PixelFormat::kYuyv});
    EXPECT_EQ(check.picture_pixels, c.length) << "run at " << c.first;
    EXPECT_EQ(check.longest_row_run, c.length) << "run at " << c.first;
  }
  // Chroma only: the pair (pixels 40, 41) coloured, both pixels picture.
  std::vector<std::uint8_t> frame = black;
  frame[2 * 40 + 1] = 0;  // U of the pair
  frame[2 * 40 + 3] = 0;  // V: |U − 128| + |V − 128| = 256
  CorruptFrameParams lenient;
  lenient.black_chroma_max = 255;
  const FrameCheck check =
      CorruptFrameDetector(camera, lenient).Check({frame.data(), frame.size(), 640, 480, PixelFormat::kYuyv});
  EXPECT_EQ(check.picture_pixels, 2);
  EXPECT_EQ(check.longest_row_run, 2);
  frame[2 * 40 + 3] = 1;  // 255: not above the bound
  EXPECT_EQ(CorruptFrameDetector(camera, lenient).Check({frame.data(), frame.size(), 640, 480, PixelFormat::kYuyv})
                .picture_pixels,
            0);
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
