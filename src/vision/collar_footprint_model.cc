#include "omniform/vision/collar_footprint_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace omniform::vision {
namespace {

// Grid of quads over the visible band: fine enough that the polygonal
// outline's error in centroid and area is far below a pixel (it is O(h²)).
constexpr int kArcSteps = 48;
constexpr int kHeightSteps = 8;

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("collar footprint: " + what);
}

double Lerp(double a, double b, double t) { return a + (b - a) * t; }

}  // namespace

CollarFootprintModel::CollarFootprintModel(const config::CameraParams& camera, const config::CollarParams& collar,
                                           const CollarFootprintParams& params)
    : camera_(camera), collar_(collar), params_(params) {
  Require(collar.radius > 0.0 && std::isfinite(collar.radius), "collar radius must be > 0");
  Require(std::isfinite(collar.height), "collar height must be finite");
  Require(collar.band_height > 0.0 && std::isfinite(collar.band_height), "collar band_height must be > 0");
  Require(params.min_range > collar.radius, "min_range " + std::to_string(params.min_range) +
                                                " must exceed the collar radius " + std::to_string(collar.radius));
  Require(params.max_range > params.min_range && std::isfinite(params.max_range), "max_range must exceed min_range");
  Require(params.table_size >= 8, "table_size must be >= 8");
  Require(std::abs(collar.height - camera.mount_height) >= 0.01,
          "collar height " + std::to_string(collar.height) + " m is within 0.01 m of the viewpoint's height " +
              std::to_string(camera.mount_height) + " m: level rays give no range");
  table_.reserve(static_cast<std::size_t>(params.table_size));
  const double ratio = params.max_range / params.min_range;
  for (int k = 0; k < params.table_size; ++k) {
    const double range = params.min_range * std::pow(ratio, k / static_cast<double>(params.table_size - 1));
    const std::optional<Entry> entry = Compute(range);
    Require(entry.has_value(), "the camera cannot image a collar at range " + std::to_string(range) + " m");
    Require(table_.empty() || entry->flat_floor_range > table_.back().flat_floor_range,
            "centroid ray not monotonic in range near " + std::to_string(range) + " m; raise min_range");
    table_.push_back(*entry);
  }
}

std::optional<CollarFootprintModel::Entry> CollarFootprintModel::Compute(double range) const {
  const double radius = collar_.radius;
  const double half_arc = std::acos(radius / range);  // the band faces the viewpoint where cos φ > R / ρ
  const double bottom = collar_.height - 0.5 * collar_.band_height - camera_.Params().mount_height;
  Eigen::Vector2d grid[kArcSteps + 1][kHeightSteps + 1];
  for (int i = 0; i <= kArcSteps; ++i) {
    const double phi = -half_arc + 2.0 * half_arc * i / kArcSteps;
    for (int j = 0; j <= kHeightSteps; ++j) {
      const Eigen::Vector3d point(range - radius * std::cos(phi), radius * std::sin(phi),
                                  bottom + collar_.band_height * j / kHeightSteps);
      const std::optional<Eigen::Vector2d> m = camera_.ProjectToNormalized(point);
      if (!m) return std::nullopt;
      grid[i][j] = *m;
    }
  }
  // Area and first and second moments of the union of the projected quads
  // (Green's theorem per polygon; signs cancel because every quad has the
  // same orientation).
  double area = 0, first_x = 0, first_y = 0, second_xx = 0, second_yy = 0;
  for (int i = 0; i < kArcSteps; ++i) {
    for (int j = 0; j < kHeightSteps; ++j) {
      const Eigen::Vector2d corners[4] = {grid[i][j], grid[i + 1][j], grid[i + 1][j + 1], grid[i][j + 1]};
      for (int e = 0; e < 4; ++e) {
        const Eigen::Vector2d& a = corners[e];
        const Eigen::Vector2d& b = corners[(e + 1) % 4];
        const double cross = a.x() * b.y() - b.x() * a.y();
        area += cross / 2.0;
        first_x += (a.x() + b.x()) * cross / 6.0;
        first_y += (a.y() + b.y()) * cross / 6.0;
        second_xx += (a.x() * a.x() + a.x() * b.x() + b.x() * b.x()) * cross / 12.0;
        second_yy += (a.y() * a.y() + a.y() * b.y() + b.y() * b.y()) * cross / 12.0;
      }
    }
  }
  if (!(std::abs(area) > 0.0)) return std::nullopt;
  const Eigen::Vector2d centroid(first_x / area, first_y / area);
  const std::optional<Eigen::Vector3d> ray = camera_.LiftNormalized(centroid);
  if (!ray) return std::nullopt;
  const std::optional<double> flat = FlatFloorRange(*ray);
  if (!flat) return std::nullopt;
  const config::CameraParams& k = camera_.Params();
  Entry entry;
  entry.flat_floor_range = *flat;
  entry.footprint.range = range;
  entry.footprint.area_px = std::abs(area) * k.fx * k.fy;
  // Bearing 0: the image radius is the normalized plane's x axis.
  entry.footprint.radial_sigma_px = std::sqrt(std::max(0.0, second_xx / area - centroid.x() * centroid.x())) * k.fx;
  entry.footprint.tangential_sigma_px = std::sqrt(std::max(0.0, second_yy / area - centroid.y() * centroid.y())) * k.fy;
  return entry;
}

std::optional<double> CollarFootprintModel::FlatFloorRange(const Eigen::Vector3d& ray_body) const {
  const double rise = collar_.height - camera_.Params().mount_height;
  if (!ray_body.allFinite() || !(ray_body.z() * rise > 0.0)) return std::nullopt;
  const double range = rise / ray_body.z() * std::hypot(ray_body.x(), ray_body.y());
  if (!std::isfinite(range)) return std::nullopt;
  return range;
}

std::optional<double> CollarFootprintModel::RangeFromRay(const Eigen::Vector3d& ray_body) const {
  const std::optional<double> flat = FlatFloorRange(ray_body);
  if (!flat || *flat < table_.front().flat_floor_range || *flat > table_.back().flat_floor_range) return std::nullopt;
  const auto upper = std::lower_bound(table_.begin(), table_.end(), *flat,
                                      [](const Entry& e, double value) { return e.flat_floor_range < value; });
  if (upper == table_.begin()) return upper->footprint.range;
  const Entry& high = *upper;
  const Entry& low = *(upper - 1);
  const double t = (*flat - low.flat_floor_range) / (high.flat_floor_range - low.flat_floor_range);
  return Lerp(low.footprint.range, high.footprint.range, t);
}

std::optional<ExpectedFootprint> CollarFootprintModel::AtRange(double range) const {
  if (!(range >= table_.front().footprint.range && range <= table_.back().footprint.range)) return std::nullopt;
  const auto upper = std::lower_bound(table_.begin(), table_.end(), range,
                                      [](const Entry& e, double value) { return e.footprint.range < value; });
  if (upper == table_.begin()) return upper->footprint;
  const ExpectedFootprint& high = upper->footprint;
  const ExpectedFootprint& low = (upper - 1)->footprint;
  const double t = (range - low.range) / (high.range - low.range);
  ExpectedFootprint footprint;
  footprint.range = range;
  footprint.area_px = Lerp(low.area_px, high.area_px, t);
  footprint.radial_sigma_px = Lerp(low.radial_sigma_px, high.radial_sigma_px, t);
  footprint.tangential_sigma_px = Lerp(low.tangential_sigma_px, high.tangential_sigma_px, t);
  return footprint;
}

std::optional<ExpectedFootprint> CollarFootprintModel::AtPixel(const Eigen::Vector2d& centroid_pixel) const {
  const std::optional<Eigen::Vector3d> ray = camera_.Lift(centroid_pixel);
  if (!ray) return std::nullopt;
  const std::optional<double> range = RangeFromRay(*ray);
  if (!range) return std::nullopt;
  return AtRange(*range);
}

}  // namespace omniform::vision
