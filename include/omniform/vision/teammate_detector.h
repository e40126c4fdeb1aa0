#pragma once
// Teammates in one omni frame: segment the collar colours, extract blobs,
// identify each blob's teammate by its colour, check its shape, and turn its
// centroid into bearing and range with their standard deviations (paper §V:
// "by taking the center of gravity of the extracted collars ... each robot
// can compute reliable estimates of the direction vectors to its teammates";
// range from the radial image position of a collar of known height).
//
// Bearing β [rad, (−π, π]]: angle of the centroid's ray in the observer's
// body frame (x forward, y left; CatadioptricCamera), counter-clockwise from
// forward. Range ρ [m]: horizontal distance from the observer's viewpoint
// (its vertical camera axis) to the teammate's collar axis
// (CollarFootprintModel). Uncertainty: the centroid is taken as an isotropic
// Gaussian with centroid_sigma_px per axis, propagated to (β, ρ) through the
// geometry by the Jacobian (central differences of the whole pixel → (β, ρ)
// map), so ρ's sigma grows as the blob nears the horizon.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "omniform/config/robot_config.h"
#include "omniform/vision/catadioptric_camera.h"
#include "omniform/vision/collar_footprint_model.h"
#include "omniform/vision/image_view.h"
#include "omniform/vision/run_length_blob_extractor.h"
#include "omniform/vision/yuv_lut_segmenter.h"

namespace omniform::vision {

/// A robot the observer may see: its number, its collar colour (a name in
/// the palette) and its collar's geometry.
struct Teammate {
  int robot = 0;
  std::string color;
  config::CollarParams collar;
};

struct TeammateDetectorParams {
  int min_area_px = 8;             ///< [px] smaller blobs are noise (>= 1)
  /// [grey levels] each colour's U and V intervals that lie wholly on one
  /// side of grey (128) are extended this far toward it (never past it), for
  /// the desaturation a collar's colour suffers on the way to a JPEG frame:
  /// a paint outside the RGB gamut is clipped in the BGR conversion (the
  /// simulator's blue, YUV 128/198/128, comes back with U ≈ 174-190) and 4:2:0
  /// chroma and its quantization mix the band's colour with its surroundings.
  /// 8 keeps the default palette's boxes (centres 49-50 apart, ±20) disjoint
  /// and stays ≥ 30 from grey, far from the floor and the obstacles (≤ 22).
  /// (0..64)
  int desaturation_tolerance = 8;
  double max_area_ratio = 2.5;     ///< accepted measured/expected area in [1/r, r] (> 1)
  double max_spread_ratio = 2.0;   ///< same for the radial and tangential spreads (> 1)
  double centroid_sigma_px = 0.5;  ///< [px] centroid noise per axis (> 0)
  CollarFootprintParams footprint;
};

/// One teammate seen in one frame (fields as omniform_msgs::detection_t).
struct Detection {
  int teammate = 0;            ///< robot number from the collar colour
  int color = 0;               ///< colour index, 0..7
  double bearing = 0.0;        ///< [rad] (−π, π], body frame
  double range = 0.0;          ///< [m]
  double bearing_sigma = 0.0;  ///< [rad] one standard deviation
  double range_sigma = 0.0;    ///< [m]
  double centroid_u = 0.0;     ///< [px]
  double centroid_v = 0.0;     ///< [px]
  int area = 0;                ///< [px]
  double quality = 0.0;        ///< 0..1, agreement of the blob's shape with the expected footprint
};

/// `colors` with every U and V interval that lies wholly above grey (min >
/// 128) lowered, or wholly below it (max < 128) raised, by `tolerance`, but
/// not past 128; intervals that contain grey, and Y, are left alone.
std::vector<config::ColorConfig> WidenTowardGrey(std::vector<config::ColorConfig> colors, int tolerance);

class TeammateDetector {
 public:
  /// `colors` are the palette's boxes as configured; the segmenter uses them
  /// widened by params.desaturation_tolerance (WidenTowardGrey).
  /// Throws std::invalid_argument when a teammate's colour is not in
  /// `colors`, two teammates share a colour, or a parameter is out of range
  /// (and whatever the segmenter, camera and footprint model throw).
  TeammateDetector(const config::CameraParams& camera, const std::vector<config::ColorConfig>& colors,
                   const std::vector<Teammate>& teammates, const TeammateDetectorParams& params = {});

  /// Every teammate visible in `image`, at most one per colour (the blob of
  /// best quality, then largest area, among those that pass the checks),
  /// ordered by colour. A malformed frame returns its status and no detection.
  ImageStatus Detect(const ImageView& image, std::vector<Detection>* detections);

  /// Bearing, range, sigmas and quality of one blob of the frame last given
  /// to Detect; nullopt when its colour is no teammate's, it is under
  /// min_area, it touches the frame's border (a cut collar's centroid is
  /// biased), its ray gives no range in the model's span, or its shape
  /// fails the check.
  std::optional<Detection> Measure(const Blob& blob) const;

  /// Bearing [rad] and range [m] of a centroid seen in colour `color`'s teammate.
  std::optional<Eigen::Vector2d> BearingAndRange(const Eigen::Vector2d& centroid, int color) const;

  const YuvLutSegmenter& Segmenter() const { return segmenter_; }
  const CatadioptricCamera& Camera() const { return camera_; }
  /// The blobs of the last Detect (all colours, at least min_area), for diagnostics.
  const std::vector<Blob>& LastBlobs() const { return blobs_; }
  /// Blobs of a teammate's colour that Measure refused in the last Detect (shape, area, range span).
  int LastRejectedBlobs() const { return rejected_blobs_; }

 private:
  CatadioptricCamera camera_;
  YuvLutSegmenter segmenter_;
  TeammateDetectorParams params_;
  RunLengthBlobExtractor extractor_;
  std::vector<int> robot_of_color_;                           // 0: no teammate wears it
  std::vector<std::shared_ptr<const CollarFootprintModel>> models_;  // per colour, null: no teammate
  int image_width_ = 0;  // of the frame being measured
  int image_height_ = 0;
  std::vector<Blob> blobs_;
  int rejected_blobs_ = 0;
};

}  // namespace omniform::vision
