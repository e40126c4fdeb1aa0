#include "omniform/vision/teammate_detector.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <stdexcept>

namespace omniform::vision {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Step of the central differences [px]: far below a collar's size, far above
// the round-off of the lift (about 1e-12 px).
constexpr double kJacobianStepPx = 0.25;
// Floor of a spread [px] in the shape check: a blob one or two pixels thick
// cannot resolve spreads below this, so neither side of a ratio goes under it.
constexpr double kMinSpreadPx = 0.5;

double WrapAngle(double angle) {
  angle = std::remainder(angle, 2.0 * kPi);
  return angle <= -kPi ? angle + 2.0 * kPi : angle;
}

// 1 at ratio 1, falling linearly in |log ratio| to 0 at the tolerance; < 0 outside it.
double Agreement(double measured, double expected, double tolerance) {
  return 1.0 - std::abs(std::log(measured / expected)) / std::log(tolerance);
}

}  // namespace

std::vector<config::ColorConfig> WidenTowardGrey(std::vector<config::ColorConfig> colors, int tolerance) {
  constexpr int kGrey = 128;
  for (config::ColorConfig& color : colors) {
    for (std::array<int, 2>* interval : {&color.u, &color.v}) {
      if ((*interval)[0] > kGrey) (*interval)[0] = std::max(kGrey, (*interval)[0] - tolerance);
      if ((*interval)[1] < kGrey) (*interval)[1] = std::min(kGrey, (*interval)[1] + tolerance);
    }
  }
  return colors;
}

TeammateDetector::TeammateDetector(const config::CameraParams& camera, const std::vector<config::ColorConfig>& colors,
                                   const std::vector<Teammate>& teammates, const TeammateDetectorParams& params)
    : camera_(camera),
      segmenter_(WidenTowardGrey(colors, params.desaturation_tolerance)),
      params_(params),
      extractor_(params.min_area_px) {
  if (params.desaturation_tolerance < 0 || params.desaturation_tolerance > 64) {
    throw std::invalid_argument("TeammateDetector: desaturation_tolerance must be in [0, 64]");
  }
  if (!(params.max_area_ratio > 1.0)) throw std::invalid_argument("TeammateDetector: max_area_ratio must be > 1");
  if (!(params.max_spread_ratio > 1.0)) throw std::invalid_argument("TeammateDetector: max_spread_ratio must be > 1");
  if (!(params.centroid_sigma_px > 0.0)) throw std::invalid_argument("TeammateDetector: centroid_sigma_px must be > 0");
  if (!(params.max_band_range_mismatch > 0.0 && params.max_band_range_mismatch < 1.0)) {
    throw std::invalid_argument("TeammateDetector: max_band_range_mismatch must be in (0, 1)");
  }
  const int num_colors = segmenter_.NumColors();
  robot_of_color_.assign(static_cast<std::size_t>(num_colors), 0);
  models_.resize(static_cast<std::size_t>(num_colors));
  two_band_of_pair_.assign(static_cast<std::size_t>(num_colors * num_colors), -1);
  band_color_.assign(static_cast<std::size_t>(num_colors), false);
  std::vector<int> band_wearer(static_cast<std::size_t>(num_colors), 0);
  const auto color_of = [this](const Teammate& teammate, const std::string& name) {
    const int color = segmenter_.ColorIndex(name);
    if (color < 0) {
      throw std::invalid_argument("TeammateDetector: robot " + std::to_string(teammate.robot) + "'s colour '" + name +
                                  "' is not in the palette");
    }
    return color;
  };
  for (const Teammate& teammate : teammates) {
    const int color = color_of(teammate, teammate.color);
    if (teammate.robot <= 0) {
      throw std::invalid_argument("TeammateDetector: robot number must be >= 1, got " + std::to_string(teammate.robot));
    }
    if (!teammate.lower_color.empty()) {
      const int lower = color_of(teammate, teammate.lower_color);
      if (lower == color) {
        throw std::invalid_argument("TeammateDetector: robot " + std::to_string(teammate.robot) +
                                    "'s collar bands are both '" + teammate.color + "'");
      }
      int& pair = two_band_of_pair_[static_cast<std::size_t>(color * num_colors + lower)];
      if (pair >= 0) {
        throw std::invalid_argument("TeammateDetector: robots " + std::to_string(two_band_[static_cast<std::size_t>(pair)].robot) +
                                    " and " + std::to_string(teammate.robot) + " both wear bands '" + teammate.color +
                                    "' over '" + teammate.lower_color + "'");
      }
      pair = static_cast<int>(two_band_.size());
      TwoBandCollar collar;
      collar.robot = teammate.robot;
      collar.upper = color;
      collar.lower = lower;
      collar.whole = ModelOf(teammate.collar);
      // Each band as a collar of its own (config::CollarParams: split at the
      // collar height), for the pairing checks.
      const double half = teammate.collar.band_height / 2;
      for (const auto& [centre, model] : {std::pair{teammate.collar.height + half / 2, &collar.upper_band},
                                          std::pair{teammate.collar.height - half / 2, &collar.lower_band}}) {
        config::CollarParams band = teammate.collar;
        band.height = centre;
        band.band_height = half;
        try {
          *model = ModelOf(band);
        } catch (const std::invalid_argument&) {
          *model = nullptr;  // the band's centre level with the viewpoint: no range of its own
        }
      }
      two_band_.push_back(collar);
      for (const int band : {color, lower}) {
        band_color_[static_cast<std::size_t>(band)] = true;
        if (band_wearer[static_cast<std::size_t>(band)] == 0) band_wearer[static_cast<std::size_t>(band)] = teammate.robot;
      }
      continue;
    }
    auto& owner = robot_of_color_[static_cast<std::size_t>(color)];
    if (owner != 0) {
      throw std::invalid_argument("TeammateDetector: robots " + std::to_string(owner) + " and " +
                                  std::to_string(teammate.robot) + " both wear '" + teammate.color + "'");
    }
    owner = teammate.robot;
    models_[static_cast<std::size_t>(color)] = ModelOf(teammate.collar);
  }
  // One band seen alone (its partner hidden) would pass for the single collar.
  for (int color = 0; color < num_colors; ++color) {
    const auto c = static_cast<std::size_t>(color);
    if (robot_of_color_[c] != 0 && band_color_[c]) {
      throw std::invalid_argument("TeammateDetector: '" + segmenter_.ColorName(color) + "' is robot " +
                                  std::to_string(robot_of_color_[c]) + "'s collar and a band of robot " +
                                  std::to_string(band_wearer[c]) + "'s");
    }
  }
}

TeammateDetector::Model TeammateDetector::ModelOf(const config::CollarParams& collar) {
  // Teammates with the same collar share one table.
  for (const Model& model : model_cache_) {
    if (model->Collar().radius == collar.radius && model->Collar().height == collar.height &&
        model->Collar().band_height == collar.band_height) {
      return model;
    }
  }
  model_cache_.push_back(std::make_shared<const CollarFootprintModel>(camera_.Params(), collar, params_.footprint));
  return model_cache_.back();
}

std::optional<Eigen::Vector2d> TeammateDetector::BearingAndRange(const Eigen::Vector2d& centroid, int color) const {
  if (color < 0 || color >= segmenter_.NumColors()) return std::nullopt;
  const std::shared_ptr<const CollarFootprintModel>& model = models_[static_cast<std::size_t>(color)];
  if (!model) return std::nullopt;
  return BearingAndRangeWith(centroid, *model);
}

std::optional<Eigen::Vector2d> TeammateDetector::BearingAndRangeWith(const Eigen::Vector2d& centroid,
                                                                     const CollarFootprintModel& model) const {
  const std::optional<Eigen::Vector3d> ray = camera_.Lift(centroid);
  if (!ray) return std::nullopt;
  const std::optional<double> range = model.RangeFromRay(*ray);
  if (!range) return std::nullopt;
  return Eigen::Vector2d(WrapAngle(std::atan2(ray->y(), ray->x())), *range);
}

bool TeammateDetector::TouchesBorder(const Blob& blob) const {
  return blob.left == 0 || blob.top == 0 || blob.left + blob.width >= image_width_ ||
         blob.top + blob.height >= image_height_;
}

std::optional<Detection> TeammateDetector::Measure(const Blob& blob) const {
  if (blob.color < 0 || blob.color >= segmenter_.NumColors() || blob.area < params_.min_area_px) return std::nullopt;
  const int robot = robot_of_color_[static_cast<std::size_t>(blob.color)];
  if (robot == 0) return std::nullopt;
  std::optional<Detection> detection = MeasureWith(blob, *models_[static_cast<std::size_t>(blob.color)]);
  if (detection) detection->teammate = robot;
  return detection;
}

std::optional<Detection> TeammateDetector::MeasureWith(const Blob& blob, const CollarFootprintModel& model) const {
  // A blob cut by the frame's edge has lost part of its collar: its centroid
  // and area are biased, so it is not measured.
  if (TouchesBorder(blob)) return std::nullopt;
  const Eigen::Vector2d centroid(blob.centroid_x, blob.centroid_y);
  const std::optional<Eigen::Vector2d> measured = BearingAndRangeWith(centroid, model);
  if (!measured) return std::nullopt;
  const std::optional<ExpectedFootprint> expected = model.AtRange(measured->y());
  if (!expected) return std::nullopt;

  // Shape: the blob's spread along and across the image radius (through the
  // principal point), each pixel counted as a unit square (+1/12 px²) as the
  // model's continuous footprint is.
  const config::CameraParams& k = camera_.Params();
  Eigen::Vector2d radial(blob.centroid_x - k.cx, blob.centroid_y - k.cy);
  radial = radial.norm() > 1e-9 ? radial.normalized() : Eigen::Vector2d(1.0, 0.0);
  const Eigen::Vector2d across(-radial.y(), radial.x());
  Eigen::Matrix2d spread;
  spread << blob.variance_xx + 1.0 / 12.0, blob.covariance_xy, blob.covariance_xy, blob.variance_yy + 1.0 / 12.0;
  const double radial_sigma = std::sqrt(std::max(0.0, radial.dot(spread * radial)));
  const double across_sigma = std::sqrt(std::max(0.0, across.dot(spread * across)));
  const double area_agreement = Agreement(blob.area, expected->area_px, params_.max_area_ratio);
  const double radial_agreement = Agreement(std::max(radial_sigma, kMinSpreadPx),
                                            std::max(expected->radial_sigma_px, kMinSpreadPx), params_.max_spread_ratio);
  const double across_agreement =
      Agreement(std::max(across_sigma, kMinSpreadPx), std::max(expected->tangential_sigma_px, kMinSpreadPx),
                params_.max_spread_ratio);
  if (area_agreement < 0.0 || radial_agreement < 0.0 || across_agreement < 0.0) return std::nullopt;

  // Jacobian of (β, ρ) with respect to the centroid, by central differences.
  Eigen::Matrix2d jacobian;
  for (int axis = 0; axis < 2; ++axis) {
    Eigen::Vector2d step = Eigen::Vector2d::Zero();
    step[axis] = kJacobianStepPx;
    const std::optional<Eigen::Vector2d> plus = BearingAndRangeWith(centroid + step, model);
    const std::optional<Eigen::Vector2d> minus = BearingAndRangeWith(centroid - step, model);
    if (!plus || !minus) return std::nullopt;
    jacobian(0, axis) = WrapAngle((*plus)[0] - (*minus)[0]) / (2.0 * kJacobianStepPx);
    jacobian(1, axis) = ((*plus)[1] - (*minus)[1]) / (2.0 * kJacobianStepPx);
  }
  const Eigen::Matrix2d covariance =
      params_.centroid_sigma_px * params_.centroid_sigma_px * jacobian * jacobian.transpose();

  Detection detection;
  detection.color = blob.color;
  detection.bearing = measured->x();
  detection.range = measured->y();
  detection.bearing_sigma = std::sqrt(covariance(0, 0));
  detection.range_sigma = std::sqrt(covariance(1, 1));
  detection.centroid_u = blob.centroid_x;
  detection.centroid_v = blob.centroid_y;
  detection.area = blob.area;
  detection.quality = area_agreement * radial_agreement * across_agreement;
  return detection;
}

std::optional<Detection> TeammateDetector::MeasurePair(const Blob& upper, const Blob& lower) const {
  const int num_colors = segmenter_.NumColors();
  if (upper.color < 0 || upper.color >= num_colors || lower.color < 0 || lower.color >= num_colors) return std::nullopt;
  const int index = two_band_of_pair_[static_cast<std::size_t>(upper.color * num_colors + lower.color)];
  if (index < 0) return std::nullopt;
  const TwoBandCollar& collar = two_band_[static_cast<std::size_t>(index)];
  if (upper.area < params_.min_area_px || lower.area < params_.min_area_px) return std::nullopt;
  if (TouchesBorder(upper) || TouchesBorder(lower)) return std::nullopt;
  const std::optional<Eigen::Vector3d> upper_ray = camera_.Lift({upper.centroid_x, upper.centroid_y});
  const std::optional<Eigen::Vector3d> lower_ray = camera_.Lift({lower.centroid_x, lower.centroid_y});
  if (!upper_ray || !lower_ray) return std::nullopt;
  // Elevation order on the rays themselves (the header: in the image the
  // upper band is the outer one, whatever ξ and D).
  if (!(upper_ray->z() > lower_ray->z())) return std::nullopt;

  // The whole collar: both bands' pixels as one blob (areas, first and
  // second moments summed about the joint centroid).
  Blob whole;
  whole.color = upper.color;
  whole.area = upper.area + lower.area;
  const double wu = static_cast<double>(upper.area) / whole.area, wl = static_cast<double>(lower.area) / whole.area;
  whole.centroid_x = wu * upper.centroid_x + wl * lower.centroid_x;
  whole.centroid_y = wu * upper.centroid_y + wl * lower.centroid_y;
  const double ux = upper.centroid_x - whole.centroid_x, uy = upper.centroid_y - whole.centroid_y;
  const double lx = lower.centroid_x - whole.centroid_x, ly = lower.centroid_y - whole.centroid_y;
  whole.variance_xx = wu * (upper.variance_xx + ux * ux) + wl * (lower.variance_xx + lx * lx);
  whole.variance_yy = wu * (upper.variance_yy + uy * uy) + wl * (lower.variance_yy + ly * ly);
  whole.covariance_xy = wu * (upper.covariance_xy + ux * uy) + wl * (lower.covariance_xy + lx * ly);
  whole.left = std::min(upper.left, lower.left);
  whole.top = std::min(upper.top, lower.top);
  whole.width = std::max(upper.left + upper.width, lower.left + lower.width) - whole.left;
  whole.height = std::max(upper.top + upper.height, lower.top + lower.height) - whole.top;
  const std::optional<Eigen::Vector2d> measured =
      BearingAndRangeWith({whole.centroid_x, whole.centroid_y}, *collar.whole);
  if (!measured) return std::nullopt;
  const double range = measured->y();

  // One bearing: the bands' centroids are both on the collar's axis's
  // bearing; a band half hidden moves its centroid by at most the collar's
  // angular radius.
  const double upper_bearing = std::atan2(upper_ray->y(), upper_ray->x());
  const double lower_bearing = std::atan2(lower_ray->y(), lower_ray->x());
  const double radius = collar.whole->Collar().radius;
  if (std::abs(WrapAngle(upper_bearing - lower_bearing)) > std::asin(std::min(1.0, radius / range))) {
    return std::nullopt;
  }
  // One range: each band's own geometry puts its collar at the same place.
  double band_agreement = 1.0;
  std::optional<double> band_range;
  if (collar.upper_band && collar.lower_band) {
    const std::optional<double> upper_range = collar.upper_band->RangeFromRay(*upper_ray);
    const std::optional<double> lower_range = collar.lower_band->RangeFromRay(*lower_ray);
    if (!upper_range || !lower_range) return std::nullopt;
    if (std::abs(*upper_range - *lower_range) > params_.max_band_range_mismatch * range) return std::nullopt;
    band_range = 0.5 * (*upper_range + *lower_range);
    const std::optional<ExpectedFootprint> upper_expected = collar.upper_band->AtRange(range);
    const std::optional<ExpectedFootprint> lower_expected = collar.lower_band->AtRange(range);
    if (!upper_expected || !lower_expected) return std::nullopt;
    const double upper_area = Agreement(upper.area, upper_expected->area_px, params_.max_area_ratio);
    const double lower_area = Agreement(lower.area, lower_expected->area_px, params_.max_area_ratio);
    if (upper_area < 0.0 || lower_area < 0.0) return std::nullopt;
    band_agreement = upper_area * lower_area;
  }
  std::optional<Detection> detection = MeasureWith(whole, *collar.whole);
  if (!detection) return std::nullopt;
  detection->teammate = collar.robot;
  detection->lower_color = collar.lower;
  // The range is the mean of the bands' own ranges, not the whole collar's:
  // 4:2:2 chroma pairs (YUYV, JPEG) that straddle an edge take the mean of
  // its two sides' chroma, which stays in some colours' boxes (a colour
  // widened toward grey keeps its edge with the grey floor) and not in
  // others' (an interval that holds grey loses it), and the boundary's
  // pairs are lost to both bands. One band may thus keep its outer edge
  // while the other loses it, which moves the whole collar's centroid along
  // the radius (2-3 % of range at 1.5-2 m for red over green, measured);
  // each band's own centroid moves the other way from its band's centre
  // or not at all, so the mean of the two ranges halves that bias or
  // cancels it (two_band_collars_test). The bearing, which the image
  // radius does not carry, is the whole collar's; so are the sigmas.
  if (band_range) detection->range = *band_range;
  detection->quality *= band_agreement;
  return detection;
}

ImageStatus TeammateDetector::Detect(const ImageView& image, std::vector<Detection>* detections) {
  detections->clear();
  rejected_blobs_ = 0;
  const ImageStatus status = extractor_.Extract(segmenter_, image, &blobs_);
  if (status != ImageStatus::kOk) return status;
  image_width_ = image.width;
  image_height_ = image.height;

  // Two-band collars: every (upper, lower) pair of blobs some teammate
  // wears, best first; a blob goes to one collar at most. A collar may take
  // more than one pair (header comment: the observer tells them apart).
  struct Pair {
    Detection detection;
    std::size_t upper, lower;
  };
  std::vector<Pair> pairs;
  if (!two_band_.empty()) {
    for (std::size_t i = 0; i < blobs_.size(); ++i) {
      if (!band_color_[static_cast<std::size_t>(blobs_[i].color)]) continue;
      for (std::size_t j = 0; j < blobs_.size(); ++j) {
        if (j == i || !band_color_[static_cast<std::size_t>(blobs_[j].color)]) continue;
        if (std::optional<Detection> detection = MeasurePair(blobs_[i], blobs_[j])) pairs.push_back({*detection, i, j});
      }
    }
  }
  std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.detection.quality != b.detection.quality ? a.detection.quality > b.detection.quality
                                                      : a.detection.area > b.detection.area;
  });
  std::vector<bool> used(blobs_.size(), false);
  std::vector<Detection> found;
  struct Box {
    int left, top, right, bottom;  // inclusive
  };
  std::vector<Box> collars;
  for (const Pair& pair : pairs) {
    if (used[pair.upper] || used[pair.lower]) continue;
    used[pair.upper] = used[pair.lower] = true;
    found.push_back(pair.detection);
    const Blob& a = blobs_[pair.upper];
    const Blob& b = blobs_[pair.lower];
    collars.push_back({std::min(a.left, b.left), std::min(a.top, b.top),
                       std::max(a.left + a.width, b.left + b.width) - 1, std::max(a.top + a.height, b.top + b.height) - 1});
  }
  for (std::size_t i = 0; i < blobs_.size(); ++i) {
    if (band_color_[static_cast<std::size_t>(blobs_[i].color)] && !used[i]) ++rejected_blobs_;
  }

  for (const Blob& blob : blobs_) {
    if (robot_of_color_[static_cast<std::size_t>(blob.color)] == 0) continue;
    const bool inside_a_collar = std::any_of(collars.begin(), collars.end(), [&blob](const Box& box) {
      return blob.centroid_x >= box.left && blob.centroid_x <= box.right && blob.centroid_y >= box.top &&
             blob.centroid_y <= box.bottom;
    });
    if (inside_a_collar) {
      ++rejected_blobs_;
      continue;
    }
    const std::optional<Detection> detection = Measure(blob);
    if (!detection) {
      ++rejected_blobs_;
      continue;
    }
    detections->push_back(*detection);
  }
  detections->insert(detections->end(), found.begin(), found.end());
  // By identity, each identity's candidates best first (quality, then area).
  std::stable_sort(detections->begin(), detections->end(), [](const Detection& a, const Detection& b) {
    if (a.color != b.color) return a.color < b.color;
    if (a.lower_color != b.lower_color) return a.lower_color < b.lower_color;
    return a.quality != b.quality ? a.quality > b.quality : a.area > b.area;
  });
  return ImageStatus::kOk;
}

}  // namespace omniform::vision
