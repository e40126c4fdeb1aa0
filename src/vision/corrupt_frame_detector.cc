#include "omniform/vision/corrupt_frame_detector.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "omniform/vision/catadioptric_camera.h"

namespace omniform::vision {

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
    for (int p = span.pair_begin; p < span.pair_end; ++p, pair += 4) {
      const int chroma = std::abs(pair[1] - 128) + std::abs(pair[3] - 128);
      const bool first = chroma > chroma_max || pair[0] > luma_max;
      const bool second = chroma > chroma_max || pair[2] > luma_max;
      picture += static_cast<int>(first) + static_cast<int>(second);
      run = first ? run + 1 : 0;
      longest_run = std::max(longest_run, run);
      run = second ? run + 1 : 0;
      longest_run = std::max(longest_run, run);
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
