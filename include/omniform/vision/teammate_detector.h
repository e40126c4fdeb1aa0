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
//
// Two-band collars (config::RobotConfig::collar_bands; DESIGN.md "Vision"):
// the identity is the ordered pair (upper band's colour, lower band's
// colour). A blob of each band's colour is paired when the two lie on one
// bearing (within the collar's angular radius asin(R / ρ)), the upper band's
// centroid ray is the higher one, each band's own footprint model (half the
// band height, centred a quarter band above or below the collar height)
// gives nearly the same range, and the two together pass the whole collar's
// shape check. In the unified model the image radius of a ray grows with its
// elevation e (normalized radius cos e / (ξ − sin e), whose derivative
// (1 − ξ sin e) / (ξ − sin e)² is positive wherever the model images, sin e
// < min(ξ, 1/ξ)), so the upper band is the outer one, farther from the
// image centre, for every mirror ξ and whether the collar is below or above
// the viewpoint; the order is decided on the lifted rays, which holds under
// a distortion D too. The bearing, the shape check and the sigmas are those
// of the two blobs' pixels together — the whole collar — through the same
// CollarFootprintModel as a single collar of that geometry. The range is the
// mean of the two bands' own ranges (each band's known geometry): 4:2:2
// chroma pairs straddling an edge are kept by some colours' boxes and lost
// by others', which moves the whole collar's centroid along the image radius
// when the two bands differ; the bands' own centroids move apart or not at
// all, so their mean halves or cancels that bias (MeasurePair). A colour
// worn as a band is no single-colour identity: one band seen alone is not
// reported.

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
/// the palette) and its collar's geometry. A two-band collar has
/// `lower_color` too: `color` is then its upper band.
struct Teammate {
  int robot = 0;
  std::string color;            ///< the single collar's colour, or the upper band's
  config::CollarParams collar;
  std::string lower_color;      ///< empty: a single-colour collar; else the lower band's colour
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
  /// Two-band collars: the largest |ρ_upper − ρ_lower| / ρ accepted between
  /// the ranges each band's own footprint model gives (in (0, 1)). Both are
  /// within about 1 % of the truth on clean frames; a pair of bands from
  /// two robots on one bearing differs by their distance apart over the
  /// range, more than a truck's width (0.3 m) over 2 m = 15 %.
  double max_band_range_mismatch = 0.10;
  CollarFootprintParams footprint;
};

/// One teammate seen in one frame (fields as omniform_msgs::detection_t).
struct Detection {
  int teammate = 0;            ///< robot number from the collar colour(s)
  int color = 0;               ///< colour index, 0..7 (a two-band collar: its upper band's)
  int lower_color = -1;        ///< a two-band collar: its lower band's colour index; −1 for a single collar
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
  /// `colors`, two teammates share a colour (single) or a band pair, a
  /// two-band collar's bands are one colour, a colour is one teammate's
  /// single collar and another's band, or a parameter is out of range (and
  /// whatever the segmenter, camera and footprint model throw).
  TeammateDetector(const config::CameraParams& camera, const std::vector<config::ColorConfig>& colors,
                   const std::vector<Teammate>& teammates, const TeammateDetectorParams& params = {});

  /// Every teammate candidate visible in `image`: each blob, or pair of band
  /// blobs, that passes the checks (a blob serves one pair at most), ordered
  /// by colour (then lower band), each identity's candidates best first
  /// (quality, then area). An identity may have more than one: a collar cut
  /// in two by an occluder, or a colour misread on a far, small band (a
  /// green-orange collar read as green-yellow at 3.8 m, 40 px, in the
  /// 30-robot wedge). Keeping only the best would hand that phantom to the
  /// observers whenever its shape scores higher than the real collar; they
  /// choose instead, a leader's observer by its innovation (leader_observer.h),
  /// the others the first. A single-colour blob whose centroid lies inside a
  /// decoded two-band collar's bounding box is refused: it is the chroma of
  /// the two bands mixed at their boundary (4:2:2 pairs, JPEG), which may
  /// fall in a third colour's box. A malformed frame returns its status and
  /// no detection.
  ImageStatus Detect(const ImageView& image, std::vector<Detection>* detections);

  /// Bearing, range, sigmas and quality of one blob of the frame last given
  /// to Detect; nullopt when its colour is no teammate's, it is under
  /// min_area, it touches the frame's border (a cut collar's centroid is
  /// biased), its ray gives no range in the model's span, or its shape
  /// fails the check.
  std::optional<Detection> Measure(const Blob& blob) const;

  /// The two-band collar whose upper band is `upper`'s colour and lower band
  /// `lower`'s, measured from the two blobs of the frame last given to
  /// Detect; nullopt when no teammate wears that pair, either blob is under
  /// min_area or touches the border, `upper`'s centroid ray is not above
  /// `lower`'s, their bearings differ by more than the collar's angular
  /// radius, the bands' own ranges disagree (max_band_range_mismatch), a
  /// band's area is not its band's (max_area_ratio), or the two together
  /// fail the whole collar's checks as in Measure. Bearing, sigmas, area,
  /// centroid and quality (times the bands' area agreements) are the whole
  /// collar's; the range is the mean of the bands' own (the whole collar's
  /// where a band's centre is level with the viewpoint and has no model).
  std::optional<Detection> MeasurePair(const Blob& upper, const Blob& lower) const;

  /// Bearing [rad] and range [m] of a centroid seen in colour `color`'s teammate.
  std::optional<Eigen::Vector2d> BearingAndRange(const Eigen::Vector2d& centroid, int color) const;

  const YuvLutSegmenter& Segmenter() const { return segmenter_; }
  const CatadioptricCamera& Camera() const { return camera_; }
  /// The blobs of the last Detect (all colours, at least min_area), for diagnostics.
  const std::vector<Blob>& LastBlobs() const { return blobs_; }
  /// Blobs of a teammate's colour that Measure refused in the last Detect
  /// (shape, area, range span), and band blobs that no accepted pair took.
  int LastRejectedBlobs() const { return rejected_blobs_; }

 private:
  using Model = std::shared_ptr<const CollarFootprintModel>;
  // A two-band collar: its robot, band colours, and the footprint models of
  // the whole collar and of each band (null where a band's centre is too
  // near the viewpoint's height for its own model: that check is skipped).
  struct TwoBandCollar {
    int robot = 0;
    int upper = 0, lower = 0;
    Model whole, upper_band, lower_band;
  };
  // The model of `collar`, shared between teammates with the same geometry.
  Model ModelOf(const config::CollarParams& collar);
  std::optional<Eigen::Vector2d> BearingAndRangeWith(const Eigen::Vector2d& centroid,
                                                     const CollarFootprintModel& model) const;
  // Measure's checks and sigmas for `blob` seen as the collar of `model`;
  // teammate left 0.
  std::optional<Detection> MeasureWith(const Blob& blob, const CollarFootprintModel& model) const;
  bool TouchesBorder(const Blob& blob) const;

  CatadioptricCamera camera_;
  YuvLutSegmenter segmenter_;
  TeammateDetectorParams params_;
  RunLengthBlobExtractor extractor_;
  std::vector<int> robot_of_color_;                           // single collars; 0: no teammate wears it alone
  std::vector<std::shared_ptr<const CollarFootprintModel>> models_;  // per colour, null: no single collar
  std::vector<TwoBandCollar> two_band_;
  std::vector<int> two_band_of_pair_;  // [upper * NumColors + lower]: index into two_band_, −1: none
  std::vector<bool> band_color_;       // per colour: worn as a band
  std::vector<Model> model_cache_;
  int image_width_ = 0;  // of the frame being measured
  int image_height_ = 0;
  std::vector<Blob> blobs_;
  int rejected_blobs_ = 0;
};

}  // namespace omniform::vision
