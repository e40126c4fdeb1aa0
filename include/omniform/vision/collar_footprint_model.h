#pragma once
// What a teammate's collar looks like in the observer's omni image, as a
// function of its range: the image-area-weighted centroid ray, the blob's
// area and its spread along and across the image radius. Used two ways:
// - range (paper §V, "any robot could gauge the distance to its teammates
//   based on the radial distance to the extracted blobs"): the ray through a
//   blob's centroid meets the horizontal plane at the collar's height at the
//   flat-floor range ρ_ray; the centroid of the visible half of a cylinder
//   lies in front of its axis (by about π/4 · radius when far), so ρ_ray is
//   mapped to the axis range ρ through this model's table — unbiased where
//   ρ_ray alone is 4 % short at 2 m for a 0.10 m collar;
// - the shape check: the expected footprint of a collar seen at that range.
//
// Geometry: the floor is flat; the collar is the outer surface of a vertical
// cylinder of radius CollarParams::radius whose coloured band spans
// CollarParams::band_height centred at CollarParams::height above the floor
// (the band the renderer paints); the observer's
// viewpoint is CameraParams::mount_height above the floor and its mirror axis
// is vertical (CatadioptricCamera's frames). The visible part of the band is
// where its outward normal faces the viewpoint. The world is symmetric about
// the vertical, so the model is computed once per range at bearing 0, in the
// undistorted normalized plane (K is affine, so centroids map exactly to
// pixels; D only to second order in the blob's size).
// Units: metres, radians, pixels [px].

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "omniform/config/robot_config.h"
#include "omniform/vision/catadioptric_camera.h"

namespace omniform::vision {

struct CollarFootprintParams {
  double min_range = 0.30;    ///< [m] closest collar axis modelled (> collar radius)
  double max_range = 10.0;    ///< [m] farthest (> min_range)
  int table_size = 160;       ///< ranges tabulated, geometrically spaced (>= 8)
};

/// The image of one collar at one range.
struct ExpectedFootprint {
  double range = 0.0;                ///< [m] horizontal distance of the collar's axis from the viewpoint
  double area_px = 0.0;              ///< [px²]
  double radial_sigma_px = 0.0;      ///< [px] standard deviation of its pixels along the image radius
  double tangential_sigma_px = 0.0;  ///< [px] across the image radius
};

class CollarFootprintModel {
 public:
  /// Tabulates the footprint over [min_range, max_range]. Throws
  /// std::invalid_argument when a parameter is out of its range, when the
  /// collar's centre is within 0.01 m of the viewpoint's height (its rays
  /// are then level and give no range) or when the centroid ray is not
  /// monotonic in range over the table (min_range too close to the radius).
  CollarFootprintModel(const config::CameraParams& camera, const config::CollarParams& collar,
                       const CollarFootprintParams& params = {});

  /// The flat-floor range of §V: horizontal distance at which `ray_body`
  /// (unit, body frame) meets the plane at the collar's height; nullopt when
  /// the ray does not go towards that plane.
  std::optional<double> FlatFloorRange(const Eigen::Vector3d& ray_body) const;

  /// Range of the collar's axis [m] whose blob centroid lies on `ray_body`;
  /// nullopt outside [min_range, max_range] or for a ray that misses the plane.
  std::optional<double> RangeFromRay(const Eigen::Vector3d& ray_body) const;

  /// The footprint at `range` (interpolated); nullopt outside the table.
  std::optional<ExpectedFootprint> AtRange(double range) const;

  /// The shape-check hook: the footprint expected for a blob whose centroid
  /// is at `centroid_pixel`, i.e. at the image radius of that pixel.
  std::optional<ExpectedFootprint> AtPixel(const Eigen::Vector2d& centroid_pixel) const;

  const CatadioptricCamera& Camera() const { return camera_; }
  const config::CollarParams& Collar() const { return collar_; }

 private:
  struct Entry {
    double flat_floor_range;  // of the centroid ray, increasing along the table
    ExpectedFootprint footprint;
  };
  std::optional<Entry> Compute(double range) const;

  CatadioptricCamera camera_;
  config::CollarParams collar_;
  CollarFootprintParams params_;
  std::vector<Entry> table_;
};

}  // namespace omniform::vision
