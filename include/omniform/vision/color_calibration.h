#pragma once
// Learning a colour's YUV look-up-table box (a config::ColorConfig, the
// `colors:` entries of a scenario and the floor's `vision.floor_colors:`)
// from sample frames and a mask of the pixels that show the colour — the
// core of formation_calibrate_colors (docs/DESIGN.md "Vision").
//
// Pixels are read as YuvLutSegmenter reads a YUYV frame: each pixel's own Y
// and its pair's U and V. Robust statistics: per channel, the box spans the
// p-th to the (100 − p)-th percentile of the mask's pixels, widened by a
// margin: on Y p = luma_percentile and luma_margin (the brightness changes
// from frame to frame, and a collar's shading spreads Y); on U and V p =
// chroma_percentile and chroma_margin. The chroma trim is the larger: at a
// colour's left and right edges a YUYV pair often holds one pixel of the
// colour and one of the background, and shares their mean chroma — neither
// colour, and 5–10 % of a small collar's mask — so those pixels (and a
// stray click) must not stretch the box toward the background; Y is each
// pixel's own and has no such outliers. The margins are never narrower than
// the pixel noise calls for: noise_sigmas · σ, with σ measured in the mask
// (per channel, from the differences of neighbouring pixels — neighbouring
// pairs for U and V — by their median absolute deviation, so that the
// shading across a collar and the mixed edge pairs do not count as noise),
// and for Y at least noise_sigmas · min_luma_noise (the noise the renderer's
// model, sensing.pixel_noise, adds to every frame, which a few sample frames
// may underrepresent). Y's interval is then widened by brightness_variation
// (the frame-to-frame gain, sensing.brightness_variation): a box learned on
// one frame must hold on the next, brighter or darker one.
// The `yuv` of the result is the per-channel median of the mask: what was
// measured. It is not the colour the simulator paints (a `colors:` entry's
// `yuv`); formation_calibrate_colors keeps that one as it was.
// Evaluate says how well a box separates the colour from the rest of the
// sample frames: the fraction of mask pixels inside it (detected) and of
// the other pixels inside it (false positives).
//
// Pure: no I/O; the samples are copied in. Units: grey levels 0..255.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "omniform/config/robot_config.h"
#include "omniform/vision/image_view.h"

namespace omniform::vision {

struct CalibrationParams {
  double luma_percentile = 0.5;    ///< [%] of the mask's pixels trimmed from each end of Y, in [0, 50)
  double chroma_percentile = 10.0; ///< [%] trimmed from each end of U and of V, in [0, 50)
  int luma_margin = 12;            ///< [grey levels] added to both ends of Y's interval, 0..255
  int chroma_margin = 4;           ///< [grey levels] added to both ends of U's and V's, 0..255
  int min_pixels = 20;      ///< fewer mask pixels than this: nothing is learned (>= 1)
  double noise_sigmas = 3.0;   ///< margins at least this many σ of the pixel noise, in [0, 10]
  double min_luma_noise = 0.0; ///< [grey levels] σ of Y's noise assumed at least, in [0, 64]
  double brightness_variation = 0.0;  ///< Y's interval scaled by 1 ∓ this at its ends, in [0, 1)
};

enum class CalibrationStatus {
  kOk,
  kTooFewPixels,  ///< the masks select fewer than min_pixels pixels
};

/// How a box separates the mask's pixels from the others, over all samples.
struct CalibrationQuality {
  std::int64_t mask_pixels = 0;   ///< pixels of the masks
  std::int64_t mask_inside = 0;   ///< of them, inside the box
  std::int64_t other_pixels = 0;  ///< pixels outside the masks
  std::int64_t other_inside = 0;  ///< of them, inside the box (false positives)
  double DetectedFraction() const { return mask_pixels > 0 ? static_cast<double>(mask_inside) / static_cast<double>(mask_pixels) : 0.0; }
  double FalsePositiveFraction() const {
    return other_pixels > 0 ? static_cast<double>(other_inside) / static_cast<double>(other_pixels) : 0.0;
  }
};

struct CalibrationResult {
  CalibrationStatus status = CalibrationStatus::kTooFewPixels;
  config::ColorConfig color;   ///< the learned box (when kOk)
  CalibrationQuality quality;  ///< of that box on the samples (when kOk)
  /// [grey levels] σ of the pixel noise measured in the masks: Y, U, V.
  std::array<double, 3> noise_sigma{};
  /// [grey levels] the margins the box was widened by: Y (before the
  /// brightness scaling), U, V.
  std::array<int, 3> margins{};
};

class ColorCalibrator {
 public:
  /// Throws std::invalid_argument naming the parameter when one is out of range.
  explicit ColorCalibrator(const CalibrationParams& params = {});

  /// Adds one sample: a YUYV frame and its mask (width * height bytes,
  /// row-major, non-zero = the colour). Every sample must have the first
  /// one's size. Throws std::invalid_argument for a malformed frame
  /// (CheckYuyv), a mask of the wrong size, or a size unlike the first.
  void AddSample(const ImageView& image, const std::vector<std::uint8_t>& mask);

  int NumSamples() const { return static_cast<int>(samples_.size()); }
  /// Pixels selected by the masks so far.
  std::int64_t MaskPixels() const { return mask_pixels_; }

  /// The box of the masks' pixels, named `name`, and its quality.
  CalibrationResult Learn(const std::string& name) const;

  /// How `color`'s box separates the masks' pixels from the others.
  /// Throws std::invalid_argument for an interval outside [0, 255] or with min > max.
  CalibrationQuality Evaluate(const config::ColorConfig& color) const;

  const CalibrationParams& Params() const { return params_; }

 private:
  struct Sample {
    int width = 0, height = 0;
    std::vector<std::uint8_t> yuyv;
    std::vector<std::uint8_t> mask;
  };

  CalibrationParams params_;
  std::vector<Sample> samples_;
  std::array<std::array<std::int64_t, 256>, 3> histograms_{};  // Y, U, V of the mask pixels
  // Differences of neighbours in the masks, offset by 255: Y of adjacent
  // pixels, U and V of adjacent pairs both wholly in the mask.
  std::array<std::array<std::int64_t, 511>, 3> differences_{};
  std::int64_t mask_pixels_ = 0;
};

/// Whether the boxes of `a` and `b` share a YUV point (every channel's
/// intervals intersect): a pixel there would carry both classes.
bool BoxesOverlap(const config::ColorConfig& a, const config::ColorConfig& b);

/// The names of the entries of `others` whose boxes overlap `color`'s,
/// leaving out any entry named as `color` (the one it replaces).
std::vector<std::string> OverlappingColors(const config::ColorConfig& color,
                                           const std::vector<config::ColorConfig>& others);

}  // namespace omniform::vision
