#include "omniform/vision/corrupt_frame_detector.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "omniform/vision/catadioptric_camera.h"

namespace omniform::vision {

namespace {

// Pairs (4 bytes each) of a block: one vector test, then skipped or read.
constexpr int kBlockPairs = 16;

// Whether every pixel of the `count` YUYV pairs at `pairs` is black:
// Y <= luma_max and |U − 128| + |V − 128| <= chroma_max. A false answer may
// be wrong when chroma_max is 255 (the chroma sum is saturated at 255, so
// 255 and 256 are not told apart there) or count < 4: the caller then reads
// the block pixel by pixel, which decides exactly.
bool PairsAreBlack(const std::uint8_t* pairs, int count, int luma_max, int chroma_max) {
#if defined(__SSE2__)
  if (count < 4) return false;
  const auto byte = [](int value) { return static_cast<char>(static_cast<std::uint8_t>(value)); };
  const __m128i grey = _mm_set1_epi8(byte(128));
  // Per pair Y0 U Y1 V: the bound luma_max on the Y bytes, none (255) on the others.
  const char l = byte(luma_max), none = byte(255);
  const __m128i luma_bound = _mm_setr_epi8(l, none, l, none, l, none, l, none, l, none, l, none, l, none, l, none);
  const __m128i chroma_bound = _mm_set1_epi8(byte(std::min(chroma_max, 254)));
  const __m128i u_byte = _mm_set1_epi32(0x0000FF00);
  __m128i over = _mm_setzero_si128();
  const auto test = [&](const std::uint8_t* four_pairs) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(four_pairs));
    const __m128i deviation = _mm_or_si128(_mm_subs_epu8(v, grey), _mm_subs_epu8(grey, v));  // |b − 128|
    // |U − 128| + |V − 128| in each pair's U byte (V is 2 bytes above it).
    const __m128i chroma = _mm_and_si128(_mm_adds_epu8(deviation, _mm_srli_epi32(deviation, 16)), u_byte);
    over = _mm_or_si128(over, _mm_or_si128(_mm_subs_epu8(v, luma_bound), _mm_subs_epu8(chroma, chroma_bound)));
  };
  for (int k = 0; k + 4 <= count; k += 4) test(pairs + 4 * k);
  if (count % 4 != 0) test(pairs + 4 * (count - 4));  // the last four, overlapping
  return _mm_movemask_epi8(_mm_cmpeq_epi8(over, _mm_setzero_si128())) == 0xFFFF;
#else
  (void)pairs;
  (void)count;
  (void)luma_max;
  (void)chroma_max;
  return false;  // every block read pixel by pixel
#endif
}

}  // namespace

CorruptFrameDetector::CorruptFrameDetector(const config::CameraParams& camera, const CorruptFrameParams& params)
    : camera_(camera), params_(params) {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("CorruptFrameDetector: " + what); };
  if (params.rim_margin_px < 0) fail("rim_margin_px must be >= 0");
  if (params.black_luma_max < 0 || params.black_luma_max > 255) fail("black_luma_max must be in [0, 255]");
  if (params.black_chroma_max < 0 || params.black_chroma_max > 255) fail("black_chroma_max must be in [0, 255]");
  if (!(params.max_picture_fraction >= 0.0 && params.max_picture_fraction < 1.0)) {
    fail("max_picture_fraction must be in [0, 1)");
  }
  if (params.min_band_pixels < 1) fail("min_band_pixels must be >= 1");
  if (camera.width <= 0 || camera.height <= 0 || camera.width % 2 != 0 || camera.width > kMaxImageSide ||
      camera.height > kMaxImageSide) {
    fail("camera width must be even and positive and height positive");
  }
  const CatadioptricCamera model(camera);
  // Inside: the pixel's ray exists and is at most max_elevation above the
  // horizon (the renderer's and the real mirror's rim).
  cv::Mat inside(camera.height, camera.width, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const auto ray = model.Lift(Eigen::Vector2d(u, v));
      if (ray && std::asin(std::clamp(ray->z(), -1.0, 1.0)) <= camera.max_elevation) inside.at<std::uint8_t>(v, u) = 255;
    }
  }
  if (params.rim_margin_px > 0) {
    const int side = 2 * params.rim_margin_px + 1;
    cv::dilate(inside, inside, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(side, side)));
  }
  // The band: whole pairs both of whose pixels are outside, in row spans.
  for (int v = 0; v < camera.height; ++v) {
    const std::uint8_t* row = inside.ptr<std::uint8_t>(v);
    int begin = -1;
    for (int pair = 0; pair <= camera.width / 2; ++pair) {
      const bool outside = pair < camera.width / 2 && row[2 * pair] == 0 && row[2 * pair + 1] == 0;
      if (outside && begin < 0) begin = pair;
      if (!outside && begin >= 0) {
        spans_.push_back({v, begin, pair});
        band_pixels_ += 2 * (pair - begin);
        begin = -1;
      }
    }
  }
  has_reference_ = band_pixels_ >= params.min_band_pixels;
}

FrameCheck CorruptFrameDetector::Check(const ImageView& image) const {
  FrameCheck check;
  if (CheckYuyv(image) != ImageStatus::kOk || image.width != camera_.width || image.height != camera_.height) {
    check.problem = FrameProblem::kMalformed;
    return check;
  }
  if (!has_reference_) return check;
  const int luma_max = params_.black_luma_max, chroma_max = params_.black_chroma_max;
  int picture = 0;
  int longest_run = 0;
  for (const Span& span : spans_) {
    const std::uint8_t* pair = image.data + (static_cast<std::size_t>(span.row) * static_cast<std::size_t>(image.width) +
                                             2 * static_cast<std::size_t>(span.pair_begin)) * 2;
    int run = 0;  // picture pixels in a row, one after the other, within this span
    // A block of pairs with no picture pixel (as in every clean frame)
    // adds nothing and ends any run: skipped after one vector test.
    for (int p = span.pair_begin; p < span.pair_end;) {
      const int count = std::min(kBlockPairs, span.pair_end - p);
      if (PairsAreBlack(pair, count, luma_max, chroma_max)) {
        run = 0;
      } else {
        const std::uint8_t* last = pair + 4 * count;
        for (const std::uint8_t* q = pair; q != last; q += 4) {
          const int chroma = std::abs(q[1] - 128) + std::abs(q[3] - 128);
          const bool first = chroma > chroma_max || q[0] > luma_max;
          const bool second = chroma > chroma_max || q[2] > luma_max;
          picture += static_cast<int>(first) + static_cast<int>(second);
          run = first ? run + 1 : 0;
          longest_run = std::max(longest_run, run);
          run = second ? run + 1 : 0;
          longest_run = std::max(longest_run, run);
        }
      }
      p += count;
      pair += 4 * count;
    }
  }
  check.picture_pixels = picture;
  check.longest_row_run = longest_run;
  check.band_pixels = band_pixels_;
  if (static_cast<double>(picture) > params_.max_picture_fraction * static_cast<double>(band_pixels_) ||
      (params_.max_row_run_px > 0 && longest_run > params_.max_row_run_px)) {
    check.problem = FrameProblem::kPictureOutsideMirror;
  }
  return check;
}

}  // namespace omniform::vision
