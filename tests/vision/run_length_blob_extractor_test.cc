#include "omniform/vision/run_length_blob_extractor.h"

#include <gtest/gtest.h>

#include <random>

#include "vision_test_util.h"

namespace omniform::vision {
namespace {

using testing::CvBlob;
using testing::OpenCvBlobs;

std::vector<CvBlob> OursAsCv(const std::vector<Blob>& blobs, int color) {
  std::vector<CvBlob> out;
  for (const Blob& b : blobs) {
    if (b.color == color) out.push_back({b.area, b.left, b.top, b.width, b.height, b.centroid_x, b.centroid_y});
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Area and bounding box exactly, centroid to 1e-9 px (both are exact integer
// sums divided once, so in fact they agree to the last bit).
void ExpectSameBlobs(const std::vector<CvBlob>& ours, const std::vector<CvBlob>& theirs, const std::string& what) {
  ASSERT_EQ(ours.size(), theirs.size()) << what;
  for (std::size_t i = 0; i < ours.size(); ++i) {
    EXPECT_EQ(ours[i].area, theirs[i].area) << what << " blob " << i;
    EXPECT_EQ(ours[i].left, theirs[i].left) << what << " blob " << i;
    EXPECT_EQ(ours[i].top, theirs[i].top) << what << " blob " << i;
    EXPECT_EQ(ours[i].width, theirs[i].width) << what << " blob " << i;
    EXPECT_EQ(ours[i].height, theirs[i].height) << what << " blob " << i;
    EXPECT_NEAR(ours[i].centroid_x, theirs[i].centroid_x, 1e-9) << what << " blob " << i;
    EXPECT_NEAR(ours[i].centroid_y, theirs[i].centroid_y, 1e-9) << what << " blob " << i;
  }
}

// Class masks with every colour's bit drawn independently: ellipses, lines,
// rectangles and speckle, so the colours overlap and touch.
cv::Mat RandomClasses(int width, int height, double speckle, std::mt19937& rng) {
  cv::Mat classes(height, width, CV_8UC1, cv::Scalar(0));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int c = 0; c < 8; ++c) {
    cv::Mat bit(height, width, CV_8UC1, cv::Scalar(0));
    for (int shape = 0; shape < 6; ++shape) {
      const cv::Point centre(static_cast<int>(unit(rng) * width), static_cast<int>(unit(rng) * height));
      const cv::Size axes(1 + static_cast<int>(unit(rng) * width / 6), 1 + static_cast<int>(unit(rng) * height / 6));
      cv::ellipse(bit, centre, axes, unit(rng) * 180, 0, 360, cv::Scalar(1), shape % 3 == 0 ? 1 : cv::FILLED);
    }
    cv::line(bit, {0, static_cast<int>(unit(rng) * height)}, {width - 1, static_cast<int>(unit(rng) * height)}, 1);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        if (unit(rng) < speckle) bit.at<std::uint8_t>(y, x) ^= 1;
      }
    }
    classes |= bit * (1 << c);
  }
  return classes;
}

TEST(RunLengthBlobExtractor, AgreesWithConnectedComponentsWithStatsOnRandomMasks) {
  std::mt19937 rng(2024);
  RunLengthBlobExtractor extractor;
  int compared = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const int width = 1 + static_cast<int>(rng() % 200), height = 1 + static_cast<int>(rng() % 150);
    const double speckle = (trial % 4) * 0.15;  // up to 45 % noise: checkerboard-like runs and diagonals
    const cv::Mat classes = RandomClasses(width, height, speckle, rng);
    std::vector<Blob> blobs;
    extractor.ExtractFromClasses(classes.ptr<std::uint8_t>(), width, height, 8, &blobs);
    for (int c = 0; c < 8; ++c) {
      cv::Mat mask = (classes & (1 << c)) != 0;
      const auto theirs = OpenCvBlobs(mask, 1);
      ExpectSameBlobs(OursAsCv(blobs, c), theirs, "trial " + std::to_string(trial) + " colour " + std::to_string(c));
      compared += static_cast<int>(theirs.size());
    }
  }
  EXPECT_GT(compared, 1000) << "the masks should hold many components";
}

TEST(RunLengthBlobExtractor, SegmentsAndExtractsLikeTheOpenCvPipelineOnAYuyvFrame) {
  // Random YUYV bytes and overlapping boxes: the whole path from bytes to
  // blobs against mixChannels (YUYV -> YUV 4:4:4, pair chroma to both
  // pixels) -> inRange -> connectedComponentsWithStats.
  std::mt19937 rng(5);
  std::vector<config::ColorConfig> colors = config::DefaultColors();
  for (auto& color : colors) color.u = {color.u[0] - 30, color.u[1] + 30};  // neighbours overlap now
  const YuvLutSegmenter segmenter(colors);
  const int width = 160, height = 120;
  cv::Mat yuv = testing::TexturedFloor(width, height, 3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 60; ++i) {
    const auto& paint = colors[rng() % 8].yuv;
    cv::circle(yuv, {static_cast<int>(unit(rng) * width), static_cast<int>(unit(rng) * height)},
               1 + static_cast<int>(unit(rng) * 12), cv::Scalar(paint[0], paint[1], paint[2]), cv::FILLED);
  }
  const auto bytes = testing::PackYuyv(yuv);
  RunLengthBlobExtractor extractor(3);
  std::vector<Blob> blobs;
  ASSERT_EQ(extractor.Extract(segmenter, testing::View(bytes, width, height), &blobs), ImageStatus::kOk);
  cv::Mat packed(height, width / 2, CV_8UC4, const_cast<std::uint8_t*>(bytes.data()));
  cv::Mat yuv444(height, width / 2, CV_8UC(6));
  const int from_to[] = {0, 0, 1, 1, 3, 2, 2, 3, 1, 4, 3, 5};
  cv::mixChannels(&packed, 1, &yuv444, 1, from_to, 6);
  yuv444 = yuv444.reshape(3, height);
  for (int c = 0; c < 8; ++c) {
    const auto& color = colors[static_cast<std::size_t>(c)];
    cv::Mat mask;
    cv::inRange(yuv444, cv::Scalar(color.y[0], color.u[0], color.v[0]), cv::Scalar(color.y[1], color.u[1], color.v[1]), mask);
    ExpectSameBlobs(OursAsCv(blobs, c), OpenCvBlobs(mask, 3), color.name);
  }
}

TEST(RunLengthBlobExtractor, SecondMomentsAreThoseOfThePixels) {
  // An axis-aligned 7 x 3 rectangle: variances (7² − 1)/12 and (3² − 1)/12, no covariance.
  std::vector<std::uint8_t> classes(20 * 10, 0);
  for (int y = 4; y < 7; ++y) {
    for (int x = 5; x < 12; ++x) classes[static_cast<std::size_t>(y * 20 + x)] = 4;
  }
  RunLengthBlobExtractor extractor;
  std::vector<Blob> blobs;
  extractor.ExtractFromClasses(classes.data(), 20, 10, 8, &blobs);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_EQ(blobs[0].color, 2);
  EXPECT_DOUBLE_EQ(blobs[0].variance_xx, 48.0 / 12.0);
  EXPECT_DOUBLE_EQ(blobs[0].variance_yy, 8.0 / 12.0);
  EXPECT_DOUBLE_EQ(blobs[0].covariance_xy, 0.0);
}

TEST(RunLengthBlobExtractor, DiagonalNeighboursJoinAndMinAreaDrops) {
  // Pixels (2,1), (3,2), (4,3): one blob of three by 8-connectivity.
  std::vector<std::uint8_t> classes(8 * 5, 0);
  classes[1 * 8 + 2] = classes[2 * 8 + 3] = classes[3 * 8 + 4] = 1;
  classes[0 * 8 + 7] = 1;  // a lone pixel
  std::vector<Blob> blobs;
  RunLengthBlobExtractor(1).ExtractFromClasses(classes.data(), 8, 5, 1, &blobs);
  ASSERT_EQ(blobs.size(), 2u);
  RunLengthBlobExtractor(2).ExtractFromClasses(classes.data(), 8, 5, 1, &blobs);
  ASSERT_EQ(blobs.size(), 1u);
  EXPECT_EQ(blobs[0].area, 3);
  EXPECT_EQ(blobs[0].width, 3);
  EXPECT_DOUBLE_EQ(blobs[0].centroid_x, 3.0);
  EXPECT_THROW(RunLengthBlobExtractor(0), std::invalid_argument);
}

// ---- hand-drawn frames: defined output, no crash

class HandDrawnFrame : public ::testing::Test {
 protected:
  static constexpr int kWidth = 64, kHeight = 48;
  YuvLutSegmenter segmenter_{config::DefaultColors()};
  RunLengthBlobExtractor extractor_;
  std::vector<Blob> blobs_;
  cv::Mat yuv_{kHeight, kWidth, CV_8UC3, cv::Scalar(128, 128, 128)};
  ImageStatus Run() {
    bytes_ = testing::PackYuyv(yuv_);
    return extractor_.Extract(segmenter_, testing::View(bytes_, kWidth, kHeight), &blobs_);
  }
  std::vector<std::uint8_t> bytes_;
};

TEST_F(HandDrawnFrame, EmptyFrameHasNoBlobs) {
  EXPECT_EQ(Run(), ImageStatus::kOk);
  EXPECT_TRUE(blobs_.empty());
}

TEST_F(HandDrawnFrame, AllOneColourIsOneBlobCoveringTheFrame) {
  yuv_.setTo(testing::Paint(config::DefaultColors()[0]));
  ASSERT_EQ(Run(), ImageStatus::kOk);
  ASSERT_EQ(blobs_.size(), 1u);
  EXPECT_EQ(blobs_[0].area, kWidth * kHeight);
  EXPECT_EQ(blobs_[0].left, 0);
  EXPECT_EQ(blobs_[0].top, 0);
  EXPECT_EQ(blobs_[0].width, kWidth);
  EXPECT_EQ(blobs_[0].height, kHeight);
  EXPECT_DOUBLE_EQ(blobs_[0].centroid_x, (kWidth - 1) / 2.0);
  EXPECT_DOUBLE_EQ(blobs_[0].centroid_y, (kHeight - 1) / 2.0);
}

TEST_F(HandDrawnFrame, SinglePixelIsABlobOfOne) {
  // Written as YUYV directly: the pair (31, 32) gets green's chroma, only
  // pixel 31's luma is in green's Y range, so exactly one pixel is green.
  Run();
  std::uint8_t* pair = &bytes_[static_cast<std::size_t>((20 * kWidth + 30) * 2)];
  pair[0] = 10;   // Y of pixel 30: too dark
  pair[1] = 79;   // U
  pair[2] = 128;  // Y of pixel 31
  pair[3] = 79;   // V
  ASSERT_EQ(extractor_.Extract(segmenter_, testing::View(bytes_, kWidth, kHeight), &blobs_), ImageStatus::kOk);
  ASSERT_EQ(blobs_.size(), 1u);
  EXPECT_EQ(blobs_[0].color, 1);
  EXPECT_EQ(blobs_[0].area, 1);
  EXPECT_EQ(blobs_[0].left, 31);
  EXPECT_EQ(blobs_[0].top, 20);
  EXPECT_DOUBLE_EQ(blobs_[0].centroid_x, 31.0);
  EXPECT_DOUBLE_EQ(blobs_[0].centroid_y, 20.0);
  EXPECT_DOUBLE_EQ(blobs_[0].variance_xx, 0.0);
}

TEST_F(HandDrawnFrame, BlobsTouchingEveryBorderKeepTheirFullBoxes) {
  const auto colors = config::DefaultColors();
  cv::rectangle(yuv_, cv::Rect(0, 0, 10, 6), testing::Paint(colors[0]), cv::FILLED);                // top-left corner
  cv::rectangle(yuv_, cv::Rect(kWidth - 8, 10, 8, 30), testing::Paint(colors[1]), cv::FILLED);      // right edge
  cv::rectangle(yuv_, cv::Rect(20, kHeight - 4, 24, 4), testing::Paint(colors[2]), cv::FILLED);     // bottom edge
  cv::rectangle(yuv_, cv::Rect(0, kHeight - 1, kWidth, 1), testing::Paint(colors[3]), cv::FILLED);  // last row
  ASSERT_EQ(Run(), ImageStatus::kOk);
  ASSERT_EQ(blobs_.size(), 4u);
  EXPECT_EQ(blobs_[0].area, 60);
  EXPECT_EQ(blobs_[0].left, 0);
  EXPECT_EQ(blobs_[0].top, 0);
  EXPECT_EQ(blobs_[1].left + blobs_[1].width, kWidth);
  EXPECT_EQ(blobs_[1].area, 240);
  EXPECT_EQ(blobs_[2].area, 24 * 3);  // its last row is overdrawn by colour 3
  EXPECT_EQ(blobs_[3].area, kWidth);
  EXPECT_EQ(blobs_[3].top, kHeight - 1);
}

TEST_F(HandDrawnFrame, MalformedFramesGiveAStatusAndNoBlobs) {
  Run();
  blobs_.push_back({});
  const std::uint8_t* data = bytes_.data();
  const std::size_t size = bytes_.size();
  const struct {
    ImageView view;
    ImageStatus status;
  } cases[] = {
      {{data, size, kWidth - 1, kHeight, PixelFormat::kYuyv}, ImageStatus::kOddWidth},
      {{data, size - 1, kWidth, kHeight, PixelFormat::kYuyv}, ImageStatus::kBufferTooShort},
      {{data, size, kWidth, kHeight + 1, PixelFormat::kYuyv}, ImageStatus::kBufferTooShort},
      {{data, size, kWidth, kHeight, PixelFormat::kBgr}, ImageStatus::kWrongFormat},
      {{data, size, kWidth, kHeight, PixelFormat::kJpeg}, ImageStatus::kWrongFormat},
      {{nullptr, size, kWidth, kHeight, PixelFormat::kYuyv}, ImageStatus::kEmpty},
      {{data, size, 0, kHeight, PixelFormat::kYuyv}, ImageStatus::kEmpty},
      {{data, size, kWidth, -3, PixelFormat::kYuyv}, ImageStatus::kEmpty},
      {{data, size, 1 << 20, 2, PixelFormat::kYuyv}, ImageStatus::kTooLarge},
  };
  for (const auto& c : cases) {
    EXPECT_EQ(extractor_.Extract(segmenter_, c.view, &blobs_), c.status) << ToString(c.status);
    EXPECT_TRUE(blobs_.empty());
  }
  // A 2 x 1 frame is the smallest well-formed one.
  const std::uint8_t tiny[4] = {128, 79, 128, 79};
  EXPECT_EQ(extractor_.Extract(segmenter_, {tiny, 4, 2, 1, PixelFormat::kYuyv}, &blobs_), ImageStatus::kOk);
  ASSERT_EQ(blobs_.size(), 1u);
  EXPECT_EQ(blobs_[0].area, 2);
}

}  // namespace
}  // namespace omniform::vision
