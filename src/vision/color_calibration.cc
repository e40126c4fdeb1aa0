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

// σ of a noise from the differences of neighbouring samples (offset by 255):
// the median absolute deviation of the differences, scaled to a normal
// law's σ (1.4826) and divided by √2 (a difference carries two samples' noise).
double NoiseSigma(const std::array<std::int64_t, 511>& differences) {
  std::int64_t total = 0;
  for (const std::int64_t n : differences) total += n;
  if (total == 0) return 0.0;
  const auto median_of = [total](const auto& count_at, int size) {
    std::int64_t below = 0;
    for (int i = 0; i < size; ++i) {
      below += count_at(i);
      if (2 * below >= total) return i;
    }
    return size - 1;
  };
  const int median = median_of([&](int i) { return differences[static_cast<std::size_t>(i)]; }, 511);
  std::array<std::int64_t, 511> deviations{};
  for (int i = 0; i < 511; ++i) deviations[static_cast<std::size_t>(std::abs(i - median))] += differences[static_cast<std::size_t>(i)];
  const int mad = median_of([&](int i) { return deviations[static_cast<std::size_t>(i)]; }, 511);
  return 1.4826 * mad / std::sqrt(2.0);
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
  if (!(params.noise_sigmas >= 0.0 && params.noise_sigmas <= 10.0)) fail("noise_sigmas must be in [0, 10]");
  if (!(params.min_luma_noise >= 0.0 && params.min_luma_noise <= 64.0)) fail("min_luma_noise must be in [0, 64]");
  if (!(params.brightness_variation >= 0.0 && params.brightness_variation < 1.0)) {
    fail("brightness_variation must be in [0, 1)");
  }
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
  const auto in_mask = [&](std::size_t i) { return mask[i] != 0; };
  for (int row = 0; row < image.height; ++row) {
    const std::size_t first = static_cast<std::size_t>(row) * static_cast<std::size_t>(image.width);
    for (int x = 0; x + 1 < image.width; ++x) {
      const std::size_t i = first + static_cast<std::size_t>(x);
      if (!in_mask(i) || !in_mask(i + 1)) continue;
      ++differences_[0][static_cast<std::size_t>(255 + sample.yuyv[2 * i + 2] - sample.yuyv[2 * i])];
      // Chroma: pair x/2 and the next one, all four pixels in the mask.
      if (x % 2 == 1 && x + 2 < image.width && in_mask(i - 1) && in_mask(i + 2)) {
        const std::size_t pair = 2 * (i - 1);  // byte offset of the pair holding pixel i
        ++differences_[1][static_cast<std::size_t>(255 + sample.yuyv[pair + 5] - sample.yuyv[pair + 1])];
        ++differences_[2][static_cast<std::size_t>(255 + sample.yuyv[pair + 7] - sample.yuyv[pair + 3])];
      }
    }
  }
  samples_.push_back(std::move(sample));
}

CalibrationResult ColorCalibrator::Learn(const std::string& name) const {
  CalibrationResult result;
  if (mask_pixels_ < params_.min_pixels) return result;
  const double percentiles[3] = {params_.luma_percentile, params_.chroma_percentile, params_.chroma_percentile};
  const int fixed_margins[3] = {params_.luma_margin, params_.chroma_margin, params_.chroma_margin};
  const double noise_floor[3] = {params_.min_luma_noise, 0.0, 0.0};
  std::array<std::array<int, 2>, 3> box{};
  for (std::size_t channel = 0; channel < 3; ++channel) {
    result.noise_sigma[channel] = NoiseSigma(differences_[channel]);
    const double sigma = std::max(result.noise_sigma[channel], noise_floor[channel]);
    const int margin = std::max(fixed_margins[channel], static_cast<int>(std::ceil(params_.noise_sigmas * sigma)));
    result.margins[channel] = margin;
    const double trim = percentiles[channel] / 100.0 * static_cast<double>(mask_pixels_);
    const std::array<int, 2> range = TrimmedRange(histograms_[channel], trim);
    double low = range[0] - margin, high = range[1] + margin;
    if (channel == 0) {  // the frame's gain scales Y
      low *= 1.0 - params_.brightness_variation;
      high *= 1.0 + params_.brightness_variation;
    }
    box[channel] = {std::max(0, static_cast<int>(std::floor(low))), std::min(255, static_cast<int>(std::ceil(high)))};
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
