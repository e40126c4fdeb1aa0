#include "omniform/vision/color_calibration.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "omniform/vision/yuv_lut_segmenter.h"

namespace omniform::vision {
namespace {

// The lowest value v with more than `trim` of the histogram's counts at or
// below it, and the highest with more than `trim` at or above it.
std::array<int, 2> TrimmedRange(const std::array<std::int64_t, 256>& histogram, double trim) {
  std::array<int, 2> range{0, 255};
  double below = 0.0;
  for (int v = 0; v < 256; ++v) {
    below += static_cast<double>(histogram[static_cast<std::size_t>(v)]);
    if (below > trim) {
      range[0] = v;
      break;
    }
  }
  double above = 0.0;
  for (int v = 255; v >= 0; --v) {
    above += static_cast<double>(histogram[static_cast<std::size_t>(v)]);
    if (above > trim) {
      range[1] = v;
      break;
    }
  }
  return range;
}

int Median(const std::array<std::int64_t, 256>& histogram, std::int64_t total) {
  std::int64_t below = 0;
  for (int v = 0; v < 256; ++v) {
    below += histogram[static_cast<std::size_t>(v)];
    if (2 * below >= total) return v;
  }
  return 255;
}

bool Intersect(const std::array<int, 2>& a, const std::array<int, 2>& b) { return a[0] <= b[1] && b[0] <= a[1]; }

}  // namespace

ColorCalibrator::ColorCalibrator(const CalibrationParams& params) : params_(params) {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("ColorCalibrator: " + what); };
  if (!(params.luma_percentile >= 0.0 && params.luma_percentile < 50.0)) fail("luma_percentile must be in [0, 50)");
  if (!(params.chroma_percentile >= 0.0 && params.chroma_percentile < 50.0)) {
    fail("chroma_percentile must be in [0, 50)");
  }
  if (params.luma_margin < 0 || params.luma_margin > 255) fail("luma_margin must be in [0, 255]");
  if (params.chroma_margin < 0 || params.chroma_margin > 255) fail("chroma_margin must be in [0, 255]");
  if (params.min_pixels < 1) fail("min_pixels must be >= 1");
}

void ColorCalibrator::AddSample(const ImageView& image, const std::vector<std::uint8_t>& mask) {
  const ImageStatus status = CheckYuyv(image);
  if (status != ImageStatus::kOk) {
    throw std::invalid_argument(std::string("ColorCalibrator: sample frame: ") + ToString(status));
  }
  const std::size_t pixels = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  if (mask.size() != pixels) {
    throw std::invalid_argument("ColorCalibrator: mask has " + std::to_string(mask.size()) + " pixels, the frame " +
                                std::to_string(image.width) + " x " + std::to_string(image.height));
  }
  if (!samples_.empty() && (samples_.front().width != image.width || samples_.front().height != image.height)) {
    throw std::invalid_argument("ColorCalibrator: sample frames differ in size (" + std::to_string(image.width) + " x " +
                                std::to_string(image.height) + " after " + std::to_string(samples_.front().width) +
                                " x " + std::to_string(samples_.front().height) + ")");
  }
  Sample sample;
  sample.width = image.width;
  sample.height = image.height;
  sample.yuyv.assign(image.data, image.data + 2 * pixels);
  sample.mask = mask;
  for (std::size_t i = 0; i < pixels; ++i) {
    if (mask[i] == 0) continue;
    const std::size_t pair = 4 * (i / 2);
    ++histograms_[0][sample.yuyv[2 * i]];
    ++histograms_[1][sample.yuyv[pair + 1]];
    ++histograms_[2][sample.yuyv[pair + 3]];
    ++mask_pixels_;
  }
  samples_.push_back(std::move(sample));
}

CalibrationResult ColorCalibrator::Learn(const std::string& name) const {
  CalibrationResult result;
  if (mask_pixels_ < params_.min_pixels) return result;
  const double percentiles[3] = {params_.luma_percentile, params_.chroma_percentile, params_.chroma_percentile};
  const int margins[3] = {params_.luma_margin, params_.chroma_margin, params_.chroma_margin};
  std::array<std::array<int, 2>, 3> box{};
  for (std::size_t channel = 0; channel < 3; ++channel) {
    const double trim = percentiles[channel] / 100.0 * static_cast<double>(mask_pixels_);
    const std::array<int, 2> range = TrimmedRange(histograms_[channel], trim);
    box[channel] = {std::max(0, range[0] - margins[channel]), std::min(255, range[1] + margins[channel])};
  }
  result.color.name = name;
  result.color.y = box[0];
  result.color.u = box[1];
  result.color.v = box[2];
  result.color.yuv = {Median(histograms_[0], mask_pixels_), Median(histograms_[1], mask_pixels_),
                      Median(histograms_[2], mask_pixels_)};
  result.quality = Evaluate(result.color);
  result.status = CalibrationStatus::kOk;
  return result;
}

CalibrationQuality ColorCalibrator::Evaluate(const config::ColorConfig& color) const {
  const YuvLutSegmenter segmenter({color});
  CalibrationQuality quality;
  std::vector<std::uint8_t> classes;
  for (const Sample& sample : samples_) {
    classes.resize(static_cast<std::size_t>(sample.width));
    for (int row = 0; row < sample.height; ++row) {
      const std::size_t offset = static_cast<std::size_t>(row) * static_cast<std::size_t>(sample.width);
      segmenter.ClassifyRow(sample.yuyv.data() + 2 * offset, sample.width, classes.data());
      for (int x = 0; x < sample.width; ++x) {
        const bool inside = classes[static_cast<std::size_t>(x)] != 0;
        if (sample.mask[offset + static_cast<std::size_t>(x)] != 0) {
          ++quality.mask_pixels;
          quality.mask_inside += inside;
        } else {
          ++quality.other_pixels;
          quality.other_inside += inside;
        }
      }
    }
  }
  return quality;
}

bool BoxesOverlap(const config::ColorConfig& a, const config::ColorConfig& b) {
  return Intersect(a.y, b.y) && Intersect(a.u, b.u) && Intersect(a.v, b.v);
}

std::vector<std::string> OverlappingColors(const config::ColorConfig& color,
                                           const std::vector<config::ColorConfig>& others) {
  std::vector<std::string> names;
  for (const config::ColorConfig& other : others) {
    if (other.name != color.name && BoxesOverlap(color, other)) names.push_back(other.name);
  }
  return names;
}

}  // namespace omniform::vision
