#pragma once
// The robot's single-viewpoint catadioptric camera in the unified projection
// model, with exactly cv::omnidir's calibration (DESIGN.md "Vision"; paper §V:
// "every point in the omnidirectional image can be associated with a unique
// ray through the focal point"). A user's cv::omnidir::calibrate result
// (K, D, ξ) drops in through config::CameraParams.
//
// Forward model (cv::omnidir::projectPoints): a point X in the camera frame
// goes to the unit sphere, Xs = X / |X|, then to the normalized plane
// m = (Xs.x, Xs.y) / (Xs.z + ξ), is distorted with D = (k1, k2, p1, p2)
// (radial k1 r² + k2 r⁴, tangential p1, p2), and mapped by
// K = [fx skew cx; 0 fy cy] to the pixel (u, v).
//
// Frames (metres; pixels [px] with (0, 0) the centre of the top-left pixel):
// - body frame: origin at the single viewpoint, which is mount_height above
//   the floor on the robot's vertical axis; x forward, y left, z up.
// - camera frame (cv::omnidir's): the mirror axis is the vertical, and the
//   camera frame's z axis points DOWN, towards the floor; x_cam = x_body,
//   y_cam = −y_body, z_cam = −z_body (a half turn about the body x axis).
//   So the image is a top-down map of the surroundings: forward is to the
//   right of (cx, cy), the robot's left is up, the floor near the robot is
//   near the image centre and the horizon is the circle of radius fx/ξ
//   (180 px by default, ξ = 1; with D = 0 and no skew).

#include <optional>

#include <Eigen/Core>

#include "omniform/config/robot_config.h"

namespace omniform::vision {

class CatadioptricCamera {
 public:
  /// Throws std::invalid_argument naming the field when fx or fy is not
  /// positive, ξ is negative, or a parameter is not finite.
  explicit CatadioptricCamera(const config::CameraParams& params);

  const config::CameraParams& Params() const { return params_; }

  static Eigen::Vector3d BodyToCamera(const Eigen::Vector3d& body) { return {body.x(), -body.y(), -body.z()}; }
  static Eigen::Vector3d CameraToBody(const Eigen::Vector3d& camera) { return {camera.x(), -camera.y(), -camera.z()}; }

  /// Pixel of a point given in the body frame [m], as cv::omnidir::projectPoints
  /// computes it; nullopt for the viewpoint itself or a direction the model
  /// cannot image (Xs.z ≤ −min(ξ, 1/ξ), e.g. straight up for ξ = 1).
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point_body) const;

  /// Unit ray in the body frame through the viewpoint and `pixel`: the exact
  /// inverse of Project (distortion inverted by Newton's method to 1e-15);
  /// nullopt when the pixel is outside the model's image or the distortion
  /// cannot be inverted there.
  std::optional<Eigen::Vector3d> Lift(const Eigen::Vector2d& pixel) const;

  /// Undistorted normalized-plane point m of a body-frame point (no D, no K).
  std::optional<Eigen::Vector2d> ProjectToNormalized(const Eigen::Vector3d& point_body) const;
  /// Unit body-frame ray of an undistorted normalized-plane point.
  std::optional<Eigen::Vector3d> LiftNormalized(const Eigen::Vector2d& normalized) const;
  /// Undistorted normalized-plane point of a pixel (K⁻¹, then D inverted).
  std::optional<Eigen::Vector2d> PixelToNormalized(const Eigen::Vector2d& pixel) const;
  /// Pixel of an undistorted normalized-plane point (D, then K).
  Eigen::Vector2d NormalizedToPixel(const Eigen::Vector2d& normalized) const;

 private:
  Eigen::Vector2d Distort(const Eigen::Vector2d& undistorted) const;
  std::optional<Eigen::Vector2d> Undistort(const Eigen::Vector2d& distorted) const;

  config::CameraParams params_;
  double min_sphere_z_;  // −min(ξ, 1/ξ): the lowest Xs.z the model images one to one
  bool has_distortion_;
};

}  // namespace omniform::vision
