// The calibration core of formation_calibrate_colors: boxes learned from
// masks of rendered frames detect the colour on other frames; the robust
// statistics ignore stray mask pixels; bad samples are refused.
#include "omniform/vision/color_calibration.h"

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cstdio>
#include <stdexcept>

#include "omniform/vision/obstacle_detector.h"
#include "omniform/vision/yuv_lut_segmenter.h"
#include "vision/rendered_scene_util.h"
#include "vision/vision_test_util.h"

namespace omniform::vision {
namespace {

// Robot 1 sees robots 2..4 (green, blue, yellow) and a box.
config::ScenarioConfig Scene(double turn) {
  config::ScenarioConfig scenario =
      testing::Scenario({{0.0, 0.0, turn}, {1.1, 0.4, 0.3}, {-0.5, 1.3, 1.0}, {-0.9, -0.9, 2.0}}, 5);
  scenario.obstacles.push_back(testing::Box(0.6, -1.0, 0.2, 0.4, 0.3));
  scenario.sensing.corruption_fraction = 0.0;
  return scenario;
}

struct RenderedSample {
  omniform_msgs::frame_t frame;     // noisy YUYV, as the camera delivers it
  std::vector<std::uint8_t> mask;   // pixels the renderer painted in the collar's colour
  std::vector<std::uint8_t> pure;   // of them, those whose YUYV pair is all collar
};

// The mask is the truth: the renderer's 4:4:4 image before noise, where the
// pixel's chroma is the collar's paint (the renderer shades Y only). A mask
// pixel whose pair partner is background shows, in the YUYV frame, the
// pair's mean chroma — neither colour — so "the collar's pixels" that a box
// must detect are the pure pairs'.
RenderedSample Render(sim::OmniRenderer& renderer, const config::ScenarioConfig& scenario, int64_t tick,
                      const config::ColorConfig& color) {
  sim::SimWorld world(scenario);
  RenderedSample sample;
  renderer.Render(1, world, tick, &sample.frame);
  cv::Mat yuv;
  renderer.RenderYuv(1, world, &yuv);
  sample.mask.assign(yuv.total(), 0);
  for (int r = 0; r < yuv.rows; ++r) {
    for (int c = 0; c < yuv.cols; ++c) {
      const cv::Vec3b p = yuv.at<cv::Vec3b>(r, c);
      sample.mask[static_cast<std::size_t>(r * yuv.cols + c)] = p[1] == color.yuv[1] && p[2] == color.yuv[2];
    }
  }
  sample.pure = sample.mask;
  for (std::size_t i = 0; i + 1 < sample.pure.size(); i += 2) {
    if (sample.mask[i] != sample.mask[i + 1]) sample.pure[i] = sample.pure[i + 1] = 0;
  }
  return sample;
}

// The bounds: a colour learned from a mask detects that collar with
// >= 99 % of its pixels and <= 0.1 % false positives elsewhere — on a frame
// it did not learn from (another pose, another brightness and noise).
TEST(ColorCalibration, LearnedCollarBoxDetectsTheCollarOnOtherFrames) {
  const std::vector<config::ColorConfig> palette = config::DefaultColors();
  sim::OmniRenderer renderer(Scene(0.0));  // the poses come from each world
  for (int teammate = 2; teammate <= 4; ++teammate) {
    const config::ColorConfig& truth = palette[static_cast<std::size_t>(teammate - 1)];
    ColorCalibrator calibrator;
    for (int tick = 0; tick < 2; ++tick) {
      const RenderedSample sample = Render(renderer, Scene(0.4 * tick), tick, truth);
      calibrator.AddSample(testing::View(sample.frame), sample.mask);
    }
    const CalibrationResult learned = calibrator.Learn(truth.name);
    ASSERT_EQ(learned.status, CalibrationStatus::kOk);
    // The paint's chroma is inside, and no other colour of the palette or the floor overlaps.
    EXPECT_LE(learned.color.u[0], truth.yuv[1]);
    EXPECT_GE(learned.color.u[1], truth.yuv[1]);
    EXPECT_LE(learned.color.v[0], truth.yuv[2]);
    EXPECT_GE(learned.color.v[1], truth.yuv[2]);
    EXPECT_TRUE(OverlappingColors(learned.color, palette).empty()) << truth.name;
    EXPECT_TRUE(OverlappingColors(learned.color, DefaultFloorColors()).empty()) << truth.name;

    ColorCalibrator judge;
    const RenderedSample unseen = Render(renderer, Scene(2.5), 7, truth);
    judge.AddSample(testing::View(unseen.frame), unseen.pure);
    const CalibrationQuality q = judge.Evaluate(learned.color);
    ASSERT_GT(q.mask_pixels, 100);
    std::printf("[ figures  ] %s learned y [%d, %d] u [%d, %d] v [%d, %d] from %lld px; on an unseen frame: "
                "%.2f %% of %lld collar px detected, %.4f %% false positives (%lld px)\n",
                truth.name.c_str(), learned.color.y[0], learned.color.y[1], learned.color.u[0], learned.color.u[1],
                learned.color.v[0], learned.color.v[1], static_cast<long long>(calibrator.MaskPixels()),
                100.0 * q.DetectedFraction(), static_cast<long long>(q.mask_pixels), 100.0 * q.FalsePositiveFraction(),
                static_cast<long long>(q.other_inside));
    EXPECT_GE(q.DetectedFraction(), 0.99) << truth.name;
    EXPECT_LE(q.FalsePositiveFraction(), 0.001) << truth.name;
  }
}

// A drawn frame: colour (Y 100..140, U 90, V 160) in the mask, with 4 % of
// the mask's pixels wrong (U 200, V 60: as a stray click or the background
// half of a collar's edge pairs; with their pair's other pixel, 8 % of the
// mask carry a wrong chroma) and a grey rest.
TEST(ColorCalibration, PercentilesIgnoreStrayMaskPixels) {
  constexpr int kWidth = 100, kHeight = 100;
  cv::Mat yuv(kHeight, kWidth, CV_8UC3, cv::Scalar(128, 128, 128));
  std::vector<std::uint8_t> mask(kWidth * kHeight, 0);
  int stray = 0;
  for (int r = 0; r < 50; ++r) {
    for (int c = 0; c < kWidth; ++c) {
      const bool wrong = c % 25 == 0;  // 4 a row, each in a pair with a right one
      stray += wrong;
      yuv.at<cv::Vec3b>(r, c) = wrong ? cv::Vec3b(120, 200, 60) : cv::Vec3b(static_cast<std::uint8_t>(100 + (r + c) % 41), 90, 160);
      mask[static_cast<std::size_t>(r * kWidth + c)] = 255;
    }
  }
  ASSERT_EQ(stray, 200);
  const std::vector<std::uint8_t> bytes = testing::PackYuyv(yuv);
  ColorCalibrator calibrator;  // 10 % of the chroma trimmed from each end
  calibrator.AddSample(testing::View(bytes, kWidth, kHeight), mask);
  const CalibrationResult learned = calibrator.Learn("pink");
  ASSERT_EQ(learned.status, CalibrationStatus::kOk);
  EXPECT_EQ(learned.color.name, "pink");
  // The pairs holding a stray pixel have chroma (145, 110), so the true
  // chroma's box is U 90 ± margin and V 160 ± margin, whatever the strays.
  EXPECT_EQ(learned.color.u, (std::array<int, 2>{86, 94}));
  EXPECT_EQ(learned.color.v, (std::array<int, 2>{156, 164}));
  EXPECT_LE(learned.color.y[0], 100 - 12 + 1);
  EXPECT_GE(learned.color.y[1], 140 + 12 - 1);
  EXPECT_EQ(learned.color.yuv[1], 90);
  EXPECT_EQ(learned.color.yuv[2], 160);
  EXPECT_EQ(learned.quality.other_inside, 0) << "the grey half is not pink";
  // Without trimming, the strays stretch the box to their pairs' chroma.
  CalibrationParams untrimmed;
  untrimmed.chroma_percentile = 0.0;
  ColorCalibrator naive(untrimmed);
  naive.AddSample(testing::View(bytes, kWidth, kHeight), mask);
  EXPECT_GE(naive.Learn("pink").color.u[1], 145);
}

TEST(ColorCalibration, EmptyMaskLearnsNothingAndBadSamplesAreRefused) {
  std::vector<std::uint8_t> bytes(64 * 32 * 2, 128);
  const ImageView view{bytes.data(), bytes.size(), 64, 32, PixelFormat::kYuyv};
  ColorCalibrator calibrator;
  calibrator.AddSample(view, std::vector<std::uint8_t>(64 * 32, 0));
  EXPECT_EQ(calibrator.Learn("red").status, CalibrationStatus::kTooFewPixels);
  EXPECT_THROW(calibrator.AddSample(view, std::vector<std::uint8_t>(10, 1)), std::invalid_argument);
  std::vector<std::uint8_t> other(32 * 32 * 2, 128);
  EXPECT_THROW(calibrator.AddSample({other.data(), other.size(), 32, 32, PixelFormat::kYuyv},
                                    std::vector<std::uint8_t>(32 * 32, 1)),
               std::invalid_argument)
      << "a sample of another size";
  EXPECT_THROW(calibrator.AddSample({bytes.data(), 100, 64, 32, PixelFormat::kYuyv}, std::vector<std::uint8_t>(64 * 32, 1)),
               std::invalid_argument)
      << "a buffer too short";
  CalibrationParams bad;
  bad.chroma_percentile = 50;
  EXPECT_THROW(ColorCalibrator{bad}, std::invalid_argument);
  bad = {};
  bad.chroma_margin = -1;
  EXPECT_THROW(ColorCalibrator{bad}, std::invalid_argument);
}

TEST(ColorCalibration, BoxesOverlapOnlyWhenEveryChannelIntersects) {
  config::ColorConfig a;
  a.name = "a";
  a.y = {40, 220};
  a.u = {100, 120};
  a.v = {100, 120};
  config::ColorConfig b = a;
  b.name = "b";
  EXPECT_TRUE(BoxesOverlap(a, b));
  b.u = {120, 140};  // touching at 120: a pixel with U = 120 is both
  EXPECT_TRUE(BoxesOverlap(a, b));
  b.u = {121, 140};
  EXPECT_FALSE(BoxesOverlap(a, b));
  b.u = a.u;
  b.y = {0, 39};
  EXPECT_FALSE(BoxesOverlap(a, b));
  EXPECT_EQ(OverlappingColors(a, {a, b}).size(), 0u) << "its namesake is the entry it replaces";
}

}  // namespace
}  // namespace omniform::vision
