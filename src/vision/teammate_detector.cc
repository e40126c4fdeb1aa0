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
  robot_of_color_.assign(static_cast<std::size_t>(segmenter_.NumColors()), 0);
  models_.resize(static_cast<std::size_t>(segmenter_.NumColors()));
  for (const Teammate& teammate : teammates) {
    const int color = segmenter_.ColorIndex(teammate.color);
    if (color < 0) {
      throw std::invalid_argument("TeammateDetector: robot " + std::to_string(teammate.robot) + "'s colour '" +
                                  teammate.color + "' is not in the palette");
    }
    if (teammate.robot <= 0) {
      throw std::invalid_argument("TeammateDetector: robot number must be >= 1, got " + std::to_string(teammate.robot));
    }
    auto& owner = robot_of_color_[static_cast<std::size_t>(color)];
    if (owner != 0) {
      throw std::invalid_argument("TeammateDetector: robots " + std::to_string(owner) + " and " +
                                  std::to_string(teammate.robot) + " both wear '" + teammate.color + "'");
    }
    owner = teammate.robot;
    // Teammates with the same collar share one table.
    for (const auto& model : models_) {
      if (model && model->Collar().radius == teammate.collar.radius && model->Collar().height == teammate.collar.height) {
        models_[static_cast<std::size_t>(color)] = model;
      }
    }
    if (!models_[static_cast<std::size_t>(color)]) {
      models_[static_cast<std::size_t>(color)] =
          std::make_shared<const CollarFootprintModel>(camera, teammate.collar, params.footprint);
    }
  }
}

std::optional<Eigen::Vector2d> TeammateDetector::BearingAndRange(const Eigen::Vector2d& centroid, int color) const {
  if (color < 0 || color >= segmenter_.NumColors()) return std::nullopt;
  const std::shared_ptr<const CollarFootprintModel>& model = models_[static_cast<std::size_t>(color)];
  if (!model) return std::nullopt;
  const std::optional<Eigen::Vector3d> ray = camera_.Lift(centroid);
  if (!ray) return std::nullopt;
  const std::optional<double> range = model->RangeFromRay(*ray);
  if (!range) return std::nullopt;
  return Eigen::Vector2d(WrapAngle(std::atan2(ray->y(), ray->x())), *range);
}

std::optional<Detection> TeammateDetector::Measure(const Blob& blob) const {
  if (blob.color < 0 || blob.color >= segmenter_.NumColors() || blob.area < params_.min_area_px) return std::nullopt;
  const int robot = robot_of_color_[static_cast<std::size_t>(blob.color)];
  if (robot == 0) return std::nullopt;
  // A blob cut by the frame's edge has lost part of its collar: its centroid
  // and area are biased, so it is not measured.
  if (blob.left == 0 || blob.top == 0 || blob.left + blob.width >= image_width_ ||
      blob.top + blob.height >= image_height_) {
    return std::nullopt;
  }
  const Eigen::Vector2d centroid(blob.centroid_x, blob.centroid_y);
  const std::optional<Eigen::Vector2d> measured = BearingAndRange(centroid, blob.color);
  if (!measured) return std::nullopt;
  const std::optional<ExpectedFootprint> expected = models_[static_cast<std::size_t>(blob.color)]->AtRange(measured->y());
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
    const std::optional<Eigen::Vector2d> plus = BearingAndRange(centroid + step, blob.color);
    const std::optional<Eigen::Vector2d> minus = BearingAndRange(centroid - step, blob.color);
    if (!plus || !minus) return std::nullopt;
    jacobian(0, axis) = WrapAngle((*plus)[0] - (*minus)[0]) / (2.0 * kJacobianStepPx);
    jacobian(1, axis) = ((*plus)[1] - (*minus)[1]) / (2.0 * kJacobianStepPx);
  }
  const Eigen::Matrix2d covariance =
      params_.centroid_sigma_px * params_.centroid_sigma_px * jacobian * jacobian.transpose();

  Detection detection;
  detection.teammate = robot;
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

ImageStatus TeammateDetector::Detect(const ImageView& image, std::vector<Detection>* detections) {
  detections->clear();
  rejected_blobs_ = 0;
  const ImageStatus status = extractor_.Extract(segmenter_, image, &blobs_);
  if (status != ImageStatus::kOk) return status;
  image_width_ = image.width;
  image_height_ = image.height;
  std::vector<std::optional<Detection>> best(static_cast<std::size_t>(segmenter_.NumColors()));
  for (const Blob& blob : blobs_) {
    if (robot_of_color_[static_cast<std::size_t>(blob.color)] == 0) continue;
    const std::optional<Detection> detection = Measure(blob);
    if (!detection) {
      ++rejected_blobs_;
      continue;
    }
    std::optional<Detection>& slot = best[static_cast<std::size_t>(blob.color)];
    if (!slot || detection->quality > slot->quality ||
        (detection->quality == slot->quality && detection->area > slot->area)) {
      slot = detection;
    }
  }
  for (const std::optional<Detection>& detection : best) {
    if (detection) detections->push_back(*detection);
  }
  return ImageStatus::kOk;
}

}  // namespace omniform::vision
