#include "omniform/vision/obstacle_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "omniform/vision/catadioptric_camera.h"

namespace omniform::vision {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Relative step of the floor range while tracing a ray's pixels: 0.3 % of
// the range is at most 0.4 px in the image with the default camera, so no
// pixel along the ray is skipped.
constexpr double kTraceStep = 0.003;
// Neighbouring rays' contacts are "alike" within this fraction of the
// distance: along a face 1 m away seen at 80° from its normal the contact
// moves 1 m · 0.5° · tan 80° / 1 m ≈ 5 % from one ray to the next.
constexpr double kSupportTolerance = 0.15;

}  // namespace

std::vector<config::ColorConfig> DefaultFloorColors() { return config::DefaultFloorColors(); }

ObstacleDetectorParams ObstacleDetectorParamsFromConfig(const config::VisionConfig& vision) {
  ObstacleDetectorParams params;
  params.floor_colors = vision.floor_colors;
  return params;
}

std::vector<std::vector<Eigen::Vector2d>> CarriedObjectRegions(const config::ScenarioConfig& scenario, int robot) {
  const config::RobotConfig& self = scenario.RobotOrThrow(robot);
  const double c0 = std::cos(self.start.theta), s0 = std::sin(self.start.theta);
  std::vector<std::vector<Eigen::Vector2d>> regions;
  for (const config::ObjectConfig& object : scenario.objects) {
    if (!object.carried) continue;
    const double hl = object.length / 2 + object.grasp_margin, hw = object.width / 2 + object.grasp_margin;
    const double c = std::cos(object.theta), s = std::sin(object.theta);
    std::vector<Eigen::Vector2d> region;
    for (const auto& [bx, by] : {std::pair{hl, hw}, std::pair{-hl, hw}, std::pair{-hl, -hw}, std::pair{hl, -hw}}) {
      // The corner in the world, then in the robot's start frame.
      const double wx = object.x + c * bx - s * by - self.start.x;
      const double wy = object.y + s * bx + c * by - self.start.y;
      region.emplace_back(c0 * wx + s0 * wy, -s0 * wx + c0 * wy);
    }
    regions.push_back(std::move(region));
  }
  return regions;
}

bool InConvexRegion(const std::vector<Eigen::Vector2d>& region, const Eigen::Vector2d& point) {
  if (region.size() < 3) return false;
  bool any_positive = false, any_negative = false;
  for (std::size_t i = 0; i < region.size(); ++i) {
    const Eigen::Vector2d& a = region[i];
    const Eigen::Vector2d& b = region[(i + 1) % region.size()];
    const double cross = (b.x() - a.x()) * (point.y() - a.y()) - (b.y() - a.y()) * (point.x() - a.x());
    any_positive = any_positive || cross > 0.0;
    any_negative = any_negative || cross < 0.0;
  }
  return !(any_positive && any_negative);
}

ObstacleDetector::ObstacleDetector(const config::RobotConfig& self, const ObstacleDetectorParams& params)
    : self_(self), params_(params), floor_(params.floor_colors) {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("ObstacleDetector: " + what); };
  const config::CameraParams& camera = self.camera;
  const double eye = camera.mount_height;
  if (params.floor_colors.empty()) fail("floor_colors must name at least one colour");
  if (!(params.max_range > 0.0)) fail("max_range must be > 0");
  if (params.num_rays < 8) fail("num_rays must be >= 8");
  if (params.min_obstacle_run < 1) fail("min_obstacle_run must be >= 1");
  if (params.min_floor_run < 1) fail("min_floor_run must be >= 1");
  if (!(eye > 0.0)) fail("camera mount_height must be > 0");
  if (!(params.body_height >= 0.0 && params.body_height < eye)) fail("body_height must be in [0, mount_height)");
  if (!(params.body_margin_px >= 0.0)) fail("body_margin_px must be >= 0");
  if (!(params.collision_margin >= 0.0)) fail("collision_margin must be >= 0");
  if (!(params.teammate_mask_radius >= 0.0)) fail("teammate_mask_radius must be >= 0");
  for (const auto& region : params.carried_regions) {
    if (region.size() < 3) fail("a carried region needs at least 3 vertices");
  }
  if (!(self.truck.length > 0.0 && self.truck.width > 0.0)) fail("truck length and width must be > 0");
  if (camera.width <= 0 || camera.height <= 0 || camera.width % 2 != 0 || camera.width > kMaxImageSide ||
      camera.height > kMaxImageSide) {
    fail("camera width must be even and positive and height positive");
  }
  const CatadioptricCamera model(camera);

  // Where the floor is first seen past the own collar: a ray to the floor at
  // range ρ crosses the collar's radius r at height eye (1 − r / ρ), so it
  // clears a band whose top is below the eye from ρ = r eye / (eye − top).
  const double band_top = self.collar.height + self.collar.band_height / 2;
  const double band_bottom = self.collar.height - self.collar.band_height / 2;
  double collar_clear = 0.0;
  if (band_top < eye) {
    collar_clear = self.collar.radius * eye / (eye - band_top);
  } else if (band_bottom < eye) {
    fail("the robot's own collar spans the viewpoint's height: it hides the whole floor");
  }

  const double half_length = self.truck.length / 2, half_width = self.truck.width / 2;
  rays_.resize(static_cast<std::size_t>(params.num_rays));
  for (int k = 0; k < params.num_rays; ++k) {
    Ray& ray = rays_[static_cast<std::size_t>(k)];
    ray.azimuth = 2.0 * kPi * k / params.num_rays;
    const double c = std::cos(ray.azimuth), s = std::sin(ray.azimuth);
    ray.footprint_range = std::min(std::abs(c) > 1e-12 ? half_length / std::abs(c) : 1e30,
                                   std::abs(s) > 1e-12 ? half_width / std::abs(s) : 1e30);
    // Past the chassis' top edge: ρ = ρ_footprint eye / (eye − body_height).
    ray.first_visible_range = std::max(ray.footprint_range * eye / (eye - params.body_height), collar_clear);
    ray.begin = sample_offsets_.size();
    const auto edge_pixel = model.Project({ray.first_visible_range * c, ray.first_visible_range * s, -eye});
    long last_u = -1, last_v = -1;
    for (double range = ray.first_visible_range; range <= params.max_range; range *= 1.0 + kTraceStep) {
      const auto pixel = model.Project({range * c, range * s, -eye});
      if (!pixel || !edge_pixel) break;
      if ((*pixel - *edge_pixel).norm() < params.body_margin_px) continue;
      const long u = std::lround(pixel->x()), v = std::lround(pixel->y());
      if (u < 0 || v < 0 || u >= camera.width || v >= camera.height) break;
      if (u == last_u && v == last_v) continue;
      last_u = u;
      last_v = v;
      // The floor point of the pixel's own centre, which is what it shows.
      const auto centre_ray = model.Lift(Eigen::Vector2d(static_cast<double>(u), static_cast<double>(v)));
      if (!centre_ray || !(centre_ray->z() < 0.0)) continue;
      const double t = eye / -centre_ray->z();
      const auto pixel_index = static_cast<std::uint32_t>(v * camera.width + u);
      sample_offsets_.push_back(2 * pixel_index);
      sample_points_.push_back({static_cast<float>(t * centre_ray->x()), static_cast<float>(t * centre_ray->y())});
    }
    ray.end = sample_offsets_.size();
  }
  ray_distances_.assign(rays_.size(), std::nullopt);
  contacts_.resize(rays_.size());
  supported_.assign(rays_.size(), 0);
}

std::optional<ObstacleDetector::RayContact> ObstacleDetector::ContactOf(int ray) const {
  const auto r = static_cast<std::size_t>(ray);
  if (r >= ray_distances_.size() || !ray_distances_[r]) return std::nullopt;
  return contacts_[r];
}

double ObstacleDetector::FootprintClearance(const Eigen::Vector2d& point) const {
  const double dx = std::max(0.0, std::abs(point.x()) - self_.truck.length / 2);
  const double dy = std::max(0.0, std::abs(point.y()) - self_.truck.width / 2);
  return std::hypot(dx, dy);
}

FrameStatus ObstacleDetector::Detect(const ImageView& image, const std::vector<Eigen::Vector2d>& teammates,
                                     ObstacleReading* reading) {
  *reading = ObstacleReading{};
  reading->distance = params_.max_range;
  reading->footprint_clearance = params_.max_range;
  std::fill(ray_distances_.begin(), ray_distances_.end(), std::nullopt);
  if (image.width != self_.camera.width || image.height != self_.camera.height) return FrameStatus::kWrongSize;
  if (CheckYuyv(image) != ImageStatus::kOk) return FrameStatus::kBadBuffer;

  // A teammate's image: the disc of teammate_mask_radius round its axis
  // (its chassis' base), and the floor its truck and collar hide behind it —
  // along the azimuths of that disc, out to where the collar's top edge
  // meets the floor (the collar is drawn there in the image, and JPEG
  // smears its colour round it).
  const double mask = params_.teammate_mask_radius;
  const double eye = self_.camera.mount_height;
  const double collar_top = self_.collar.height + self_.collar.band_height / 2;
  const double shadow_factor = collar_top < eye ? eye / (eye - collar_top) : 1e9;
  shadows_.clear();
  for (const Eigen::Vector2d& teammate : teammates) {
    const double range = teammate.norm();
    TeammateShadow shadow;
    shadow.axis = teammate;
    shadow.bearing = std::atan2(teammate.y(), teammate.x());
    shadow.half_width = range > mask ? std::asin(mask / range) : kPi;
    shadow.near = range - mask;
    shadow.far = (range + mask) * shadow_factor;
    shadows_.push_back(shadow);
  }
  const auto near_teammate = [&](const Eigen::Vector2d& point) {
    const double range = point.norm();
    const double bearing = std::atan2(point.y(), point.x());
    for (const TeammateShadow& shadow : shadows_) {
      if ((point - shadow.axis).squaredNorm() <= mask * mask) return true;
      if (range >= shadow.near && range <= shadow.far &&
          std::abs(std::remainder(bearing - shadow.bearing, 2.0 * kPi)) <= shadow.half_width) {
        return true;
      }
    }
    return false;
  };
  const auto carried = [&](const Eigen::Vector2d& point) {
    for (const auto& region : params_.carried_regions) {
      if (InConvexRegion(region, point)) return true;
    }
    return false;
  };
  const std::uint8_t* data = image.data;
  const auto is_floor = [&](std::size_t i) {
    const std::uint32_t luma = sample_offsets_[i];
    const std::uint32_t chroma = (luma & ~3u) + 1;
    return floor_.ClassOf(data[luma], data[chroma], data[chroma + 2]) != 0;
  };
  // From sample i on, outside any run, an obstacle run (min_obstacle_run
  // non-floor samples in a row) holds one of the samples i + k − 1,
  // i + 2k − 1, … (k = min_obstacle_run: any k in a row hold one), so the
  // walk reads only those until one is not floor, then steps back to where
  // that sample's non-floor stretch began: the shorter stretches it skips
  // would have come to nothing. Returns the stretch's first sample, or
  // `end` when the ray holds no obstacle run past i.
  const auto stride = static_cast<std::size_t>(params_.min_obstacle_run);
  const auto next_stretch = [&](std::size_t i, std::size_t end) {
    std::size_t j = i + stride - 1;
    while (j < end && is_floor(j)) j += stride;
    if (j >= end) return end;
    while (j > i && !is_floor(j - 1)) --j;
    return j;
  };
  double nearest = std::numeric_limits<double>::infinity();
  double least_clearance = std::numeric_limits<double>::infinity();
  bool hidden_base = false;
  for (std::size_t r = 0; r < rays_.size(); ++r) {
    const Ray& ray = rays_[r];
    bool in_teammate = false;  // inside a run that is a teammate's truck or the carried object
    int run = 0;               // non-floor samples in a row (outside a teammate), or floor ones (inside)
    std::size_t run_start = ray.begin;
    for (std::size_t i = ray.begin; i < ray.end; ++i) {
      if (!in_teammate && run == 0 && stride > 1) {
        i = next_stretch(i, ray.end);
        if (i >= ray.end) break;
      }
      const bool floor = is_floor(i);
      if (in_teammate) {
        run = floor ? run + 1 : 0;
        if (run >= params_.min_floor_run) {
          in_teammate = false;
          run = 0;
        }
        continue;
      }
      if (floor) {
        run = 0;
        continue;
      }
      if (run++ == 0) run_start = i;
      if (run < params_.min_obstacle_run) continue;
      // An obstacle run: its contact is where the floor ended.
      Eigen::Vector2d contact;
      const bool hidden = run_start == ray.begin;
      if (hidden) {
        // The floor is hidden from the first sample on. Where that sample
        // would see the floor lies in a seen teammate's image (a truck right
        // ahead hides the floor up to the own bumper's view), it is the
        // teammate, as for any other run.
        const FloorPoint& first = sample_points_[ray.begin];
        const Eigen::Vector2d first_point(static_cast<double>(first.x), static_cast<double>(first.y));
        contact = ray.footprint_range * Eigen::Vector2d(std::cos(ray.azimuth), std::sin(ray.azimuth));
        // The carried object pressed against the own body hides the floor
        // from the first sample on, as an obstacle there would.
        if (near_teammate(first_point) || carried(first_point) || carried(contact)) {
          in_teammate = true;
          run = 0;
          continue;
        }
      } else {
        const FloorPoint& before = sample_points_[run_start - 1];
        const FloorPoint& after = sample_points_[run_start];
        contact = 0.5 * Eigen::Vector2d(static_cast<double>(before.x) + static_cast<double>(after.x),
                                        static_cast<double>(before.y) + static_cast<double>(after.y));
        if (near_teammate(contact) || carried(contact)) {
          in_teammate = true;
          run = 0;
          continue;
        }
      }
      ray_distances_[r] = contact.norm();
      contacts_[r] = {contact, hidden};
      break;
    }
  }
  // Angular support: a contact counts when a neighbouring ray has one at a
  // like distance (an obstacle's base spans rays; a JPEG artefact that
  // passes the run test is one ray wide). Unsupported contacts are dropped
  // from RayDistances too.
  const std::size_t n = rays_.size();
  const auto like = [this](std::size_t r, std::size_t other) {
    const double a = *ray_distances_[r];
    return ray_distances_[other].has_value() &&
           std::abs(*ray_distances_[other] - a) <= kSupportTolerance * std::max(a, *ray_distances_[other]);
  };
  for (std::size_t r = 0; r < n; ++r) {
    supported_[r] = ray_distances_[r].has_value() && (like(r, (r + 1) % n) || like(r, (r + n - 1) % n));
  }
  for (std::size_t r = 0; r < n; ++r) {
    if (!supported_[r]) {
      ray_distances_[r] = std::nullopt;
      continue;
    }
    const RayContact& c = contacts_[r];
    hidden_base = hidden_base || c.hidden;
    least_clearance = std::min(least_clearance, FootprintClearance(c.point));
    if (*ray_distances_[r] < nearest) {
      nearest = *ray_distances_[r];
      reading->nearest = c.point;
    }
  }
  if (std::isfinite(nearest)) {
    reading->valid = true;
    reading->distance = nearest;
    reading->direction = std::atan2(reading->nearest.y(), reading->nearest.x());
    reading->footprint_clearance = least_clearance;
    reading->collision = hidden_base || least_clearance <= params_.collision_margin;
  }
  return FrameStatus::kOk;
}

}  // namespace omniform::vision
