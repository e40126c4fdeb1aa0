#include "omniform/vision/catadioptric_camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

namespace omniform::vision {
namespace {

void RequireFinite(double value, const char* name) {
  if (!std::isfinite(value)) throw std::invalid_argument(std::string("camera: ") + name + " is not finite");
}

}  // namespace

CatadioptricCamera::CatadioptricCamera(const config::CameraParams& params) : params_(params) {
  RequireFinite(params.xi, "xi");
  RequireFinite(params.fx, "fx");
  RequireFinite(params.fy, "fy");
  RequireFinite(params.cx, "cx");
  RequireFinite(params.cy, "cy");
  RequireFinite(params.skew, "skew");
  for (double d : params.distortion) RequireFinite(d, "distortion");
  if (!(params.fx > 0.0)) throw std::invalid_argument("camera: fx must be > 0, got " + std::to_string(params.fx));
  if (!(params.fy > 0.0)) throw std::invalid_argument("camera: fy must be > 0, got " + std::to_string(params.fy));
  if (params.xi < 0.0) throw std::invalid_argument("camera: xi must be >= 0, got " + std::to_string(params.xi));
  min_sphere_z_ = params.xi == 0.0 ? 0.0 : -std::min(params.xi, 1.0 / params.xi);
  has_distortion_ = std::any_of(params.distortion.begin(), params.distortion.end(), [](double d) { return d != 0.0; });
}

Eigen::Vector2d CatadioptricCamera::Distort(const Eigen::Vector2d& m) const {
  const double k1 = params_.distortion[0], k2 = params_.distortion[1];
  const double p1 = params_.distortion[2], p2 = params_.distortion[3];
  const double x = m.x(), y = m.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + k1 * r2 + k2 * r2 * r2;
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

std::optional<Eigen::Vector2d> CatadioptricCamera::Undistort(const Eigen::Vector2d& distorted) const {
  if (!has_distortion_) return distorted;
  const double k1 = params_.distortion[0], k2 = params_.distortion[1];
  const double p1 = params_.distortion[2], p2 = params_.distortion[3];
  Eigen::Vector2d m = distorted;
  const double tolerance = 1e-15 * (1.0 + distorted.norm());
  // Newton's method on Distort(m) = distorted with the analytic Jacobian:
  // quadratic convergence from m = distorted for any calibration that is
  // one-to-one over the image, unlike the fixed-point iteration of
  // cv::omnidir::undistortPoints, which stops after a set count.
  for (int iteration = 0; iteration < 50; ++iteration) {
    const Eigen::Vector2d residual = Distort(m) - distorted;
    if (residual.norm() <= tolerance) return m;
    const double x = m.x(), y = m.y();
    const double r2 = x * x + y * y;
    const double radial = 1.0 + k1 * r2 + k2 * r2 * r2;
    const double radial_slope = k1 + 2.0 * k2 * r2;  // d radial / d r2
    Eigen::Matrix2d jacobian;
    jacobian(0, 0) = radial + 2.0 * x * x * radial_slope + 2.0 * p1 * y + 6.0 * p2 * x;
    jacobian(0, 1) = 2.0 * x * y * radial_slope + 2.0 * p1 * x + 2.0 * p2 * y;
    jacobian(1, 0) = 2.0 * x * y * radial_slope + 2.0 * p1 * x + 2.0 * p2 * y;
    jacobian(1, 1) = radial + 2.0 * y * y * radial_slope + 6.0 * p1 * y + 2.0 * p2 * x;
    const double determinant = jacobian.determinant();
    if (!(std::abs(determinant) > 1e-12)) return std::nullopt;
    m -= jacobian.inverse() * residual;
    if (!m.allFinite()) return std::nullopt;
  }
  if ((Distort(m) - distorted).norm() <= 1e-10 * (1.0 + distorted.norm())) return m;
  return std::nullopt;
}

std::optional<Eigen::Vector2d> CatadioptricCamera::ProjectToNormalized(const Eigen::Vector3d& point_body) const {
  const double norm = point_body.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) return std::nullopt;
  const Eigen::Vector3d sphere = BodyToCamera(point_body) / norm;
  if (!(sphere.z() > min_sphere_z_)) return std::nullopt;
  const double denominator = sphere.z() + params_.xi;
  return Eigen::Vector2d(sphere.x() / denominator, sphere.y() / denominator);
}

std::optional<Eigen::Vector3d> CatadioptricCamera::LiftNormalized(const Eigen::Vector2d& m) const {
  const double xi = params_.xi;
  const double r2 = m.squaredNorm();
  const double discriminant = 1.0 + (1.0 - xi * xi) * r2;
  if (!(discriminant >= 0.0) || !std::isfinite(r2)) return std::nullopt;
  // Xs = λ (m, 1) − (0, 0, ξ) with |Xs| = 1: the sphere point nearer to the
  // mirror's side, the one Project maps to m.
  const double lambda = (xi + std::sqrt(discriminant)) / (1.0 + r2);
  const Eigen::Vector3d sphere(lambda * m.x(), lambda * m.y(), lambda - xi);
  if (!(sphere.z() > min_sphere_z_)) return std::nullopt;
  return CameraToBody(sphere.normalized());
}

Eigen::Vector2d CatadioptricCamera::NormalizedToPixel(const Eigen::Vector2d& normalized) const {
  const Eigen::Vector2d d = Distort(normalized);
  return {params_.fx * d.x() + params_.skew * d.y() + params_.cx, params_.fy * d.y() + params_.cy};
}

std::optional<Eigen::Vector2d> CatadioptricCamera::PixelToNormalized(const Eigen::Vector2d& pixel) const {
  const double yd = (pixel.y() - params_.cy) / params_.fy;
  const double xd = (pixel.x() - params_.cx - params_.skew * yd) / params_.fx;
  return Undistort({xd, yd});
}

std::optional<Eigen::Vector2d> CatadioptricCamera::Project(const Eigen::Vector3d& point_body) const {
  const std::optional<Eigen::Vector2d> m = ProjectToNormalized(point_body);
  if (!m) return std::nullopt;
  return NormalizedToPixel(*m);
}

std::optional<Eigen::Vector3d> CatadioptricCamera::Lift(const Eigen::Vector2d& pixel) const {
  if (!pixel.allFinite()) return std::nullopt;
  const std::optional<Eigen::Vector2d> m = PixelToNormalized(pixel);
  if (!m) return std::nullopt;
  return LiftNormalized(*m);
}

}  // namespace omniform::vision
