#pragma once
// The obstacle detector and the collision detector of §V:
// the nearest obstacle point on the floor, its distance δ and direction in
// the robot's body frame (for SD_oC, eqs. 12–13), and a collision flag.
//
// Method. The floor is flat, so every pixel below the horizon is a ray that
// meets the floor at a known point (CatadioptricCamera::Lift, then the
// plane z = −mount_height). An obstacle standing on the floor hides the
// floor behind its base, so along each image ray outward from the robot the
// first pixel that is not floor is the obstacle's floor contact — the image
// edge where the floor ends. Walking outward, num_rays rays (every 360° /
// num_rays of azimuth) are sampled once per pixel from the robot's own body
// out to max_range; each sample is classified floor / not floor with
// look-up tables over the floor's YUV appearance (floor_colors, boxes as for
// the collar colours; the default is the simulator's tiled floor — a real
// floor's boxes are learned like a collar's). An obstacle starts at
// min_obstacle_run consecutive non-floor samples and ends at
// min_floor_run consecutive floor samples (hysteresis, so that pixel noise
// neither makes nor breaks one); its contact point is midway between the
// last floor sample and the first obstacle sample (±½ pixel along the ray:
// ±1.2 cm at 1 m with the default camera). A ray's contact counts only
// when a neighbouring ray has one within 15 % of its distance (angular
// support: a base spans rays — 0.05 m at 2.5 m is 2.3 of them — while a
// JPEG artefact that passes the run test is one ray wide). Speed: outside
// a run, the walk reads only every min_obstacle_run-th sample until one is
// not floor (a run that long holds one of them), then steps back to where
// that stretch began — the same contacts as reading every sample.
//   Why not a bare edge image: this floor has edges of its own (tile grout
// and the tiles' light/dark steps are edges as strong as an obstacle's base,
// and in one image a grout line looks exactly like the base of a face), so
// the edge that counts is the one where the floor's appearance ends.
//
// Own body: the samples start where the floor is first seen past the
// robot's own chassis (a box of the truck's footprint, body_height high)
// and collar, plus body_margin_px. An obstacle already there hides its own
// base: it is reported on the footprint's boundary along that ray.
// Teammates: a run that starts within a teammate's image is the teammate's
// chassis and collar, not an obstacle, and the search goes on past it. Its
// image: the disc of teammate_mask_radius round its collar axis (the caller
// passes where its collar detector saw them), and, along the azimuths of
// that disc, the floor its truck and collar hide behind it — out to
// (ρ + teammate_mask_radius) · eye / (eye − collar top), where its collar's
// top edge meets the floor (teammates taken to wear a collar as high as this
// robot's), since the collar is drawn there in the image and a JPEG frame
// smears its saturated colour into the floor round it (4:2:0 chroma). So an
// obstacle right behind a seen teammate is not reported while it is nearer
// than that; the teammate, which is nearer, is what the robot keeps clear of.
// A teammate whose collar is not seen is an obstacle.
// A carried object (§VI-B.4, the box the team holds in its midst): the robot
// knows it carries a box of known size at a known place in its own frame —
// the grasp the formation's shape keeps (Remark 4) — given as convex
// regions of the floor, carried_regions. A run whose floor contact (or, when
// the floor is hidden from the first sample on, that first sample's floor
// point or the footprint boundary point it is reported on) lies in one is
// the carried object, not an obstacle, and the search goes on past it, as
// past a teammate: its sides and top cover the floor out to where its top
// edge meets it, and the run ends where the floor is seen again. So the box
// pressed against the bumper is neither a collision nor the obstacle of
// SD_oC; an obstacle hidden behind it is not seen until the floor beyond the
// box is (the price of carrying it, as for a real robot's camera).
//
// Collision detector (the rule): a collision is flagged when an obstacle
// point lies within collision_margin of the truck's footprint rectangle, or
// hides the floor right at the robot's body. (The other rule one could use,
// the robot's expected image motion contradicted, needs the odometry that
// a frame does not carry.)
//
// Frames: body frame of CatadioptricCamera (x forward, y left, origin on the
// camera axis, which is the truck's centre). Units: metres, radians, pixels.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "omniform/config/robot_config.h"
#include "omniform/config/scenario_config.h"
#include "omniform/config/vision_config.h"
#include "omniform/vision/frame_decoder.h"
#include "omniform/vision/image_view.h"
#include "omniform/vision/yuv_lut_segmenter.h"

namespace omniform::vision {

/// The simulator's floor (OmniRenderer: tiles Y 150 and 120, grout Y 70,
/// chroma within 4 of grey) under its ±5 % brightness and σ = 2 noise:
/// config::DefaultFloorColors(), the default of the config's
/// `vision.floor_colors`.
std::vector<config::ColorConfig> DefaultFloorColors();

struct ObstacleDetectorParams {
  std::vector<config::ColorConfig> floor_colors = DefaultFloorColors();  ///< 1..8 YUV boxes
  double max_range = 2.5;             ///< [m] farthest floor point searched (> 0)
  int num_rays = 720;                 ///< azimuths searched (>= 8)
  /// Non-floor samples in a row that make an obstacle (>= 1). 6 (one sample
  /// a pixel: 9 cm at 1 m, 15 cm at 1.5 m): JPEG's ringing at tile edges
  /// puts runs of up to 5 light-tile pixels just outside the floor box
  /// (measured at quality 90), while an obstacle's side fills the ray from
  /// its base on (a 0.3 m side seen from ρ spans the floor ranges ρ..4ρ).
  /// The price: an obstacle whose base is within 6 samples of max_range is
  /// not seen (beyond 2.3 m with the default camera).
  int min_obstacle_run = 6;
  int min_floor_run = 3;              ///< floor samples in a row that end it (>= 1)
  double body_height = 0.15;          ///< [m] top of the robot's own chassis (< mount_height, >= 0)
  double body_margin_px = 2.5;        ///< [px] samples skipped past the own body's image (>= 0)
  double collision_margin = 0.05;     ///< [m] from the footprint (>= 0)
  double teammate_mask_radius = 0.35; ///< [m] around a teammate's axis: a truck's half diagonal + margin (>= 0)
  /// Convex polygons (3 or more vertices, either orientation), body frame
  /// [m]: where the objects the robot carries lie (above). Empty: none.
  std::vector<std::vector<Eigen::Vector2d>> carried_regions;
};

/// The parameters the scenario's `vision` section sets (floor_colors), the
/// others at their defaults.
ObstacleDetectorParams ObstacleDetectorParamsFromConfig(const config::VisionConfig& vision);

/// The grasp regions of robot `robot` (body frame, for carried_regions): for
/// each object of `scenario` with `carried`, its rectangle at the start grown
/// by its grasp_margin on every side, in the robot's start frame (from the
/// config's `objects` and `robots[].start`: what the robot is told it holds,
/// never the simulator's truth). Throws std::invalid_argument when `robot` is
/// not in `scenario`.
std::vector<std::vector<Eigen::Vector2d>> CarriedObjectRegions(const config::ScenarioConfig& scenario, int robot);

/// Whether `point` lies in the convex polygon `region` (boundary included).
bool InConvexRegion(const std::vector<Eigen::Vector2d>& region, const Eigen::Vector2d& point);

/// What one frame shows (fields as omniform_msgs::obstacle_t).
struct ObstacleReading {
  bool valid = false;              ///< an obstacle point within max_range was found
  Eigen::Vector2d nearest{0, 0};   ///< [m] body frame; (0, 0) when not valid
  double distance = 0.0;           ///< [m] δ = |nearest|; max_range when not valid
  double direction = 0.0;          ///< [rad] atan2(y, x) of nearest, (−π, π]; 0 when not valid
  bool collision = false;          ///< the collision rule fired
  double footprint_clearance = 0.0;  ///< [m] least distance of an obstacle point to the footprint (max_range if none)
};

class ObstacleDetector {
 public:
  /// `self` gives the camera, the truck's footprint and the collar of the
  /// robot whose frames these are. Throws std::invalid_argument naming the
  /// parameter when one is out of its range (and whatever the segmenter or
  /// the camera model throw).
  explicit ObstacleDetector(const config::RobotConfig& self, const ObstacleDetectorParams& params = {});

  /// The nearest obstacle in `image` (the camera's size, YUYV), ignoring
  /// obstacles that start near one of `teammates` (collar axes, body frame
  /// [m]). kWrongSize or kBadBuffer for a frame it cannot read (then
  /// `*reading` is the not-valid reading).
  FrameStatus Detect(const ImageView& image, const std::vector<Eigen::Vector2d>& teammates, ObstacleReading* reading);

  /// Per azimuth of the last Detect (index k: azimuth 2πk / num_rays): the
  /// distance [m] of that ray's obstacle contact, or nullopt (none within
  /// max_range, or one without angular support).
  const std::vector<std::optional<double>>& RayDistances() const { return ray_distances_; }
  /// [m] where the floor is first seen along azimuth `ray` (the own body's edge).
  double FirstVisibleRange(int ray) const { return rays_.at(static_cast<std::size_t>(ray)).first_visible_range; }
  /// One ray's obstacle contact in the last Detect.
  struct RayContact {
    Eigen::Vector2d point{0, 0};  ///< [m] body frame
    bool hidden = false;          ///< the base is hidden by the own body: point is on the footprint's boundary
  };
  /// Ray `ray`'s contact when RayDistances has one, else nullopt.
  std::optional<RayContact> ContactOf(int ray) const;
  int NumRays() const { return params_.num_rays; }
  /// [m] least distance of `point` (body frame) to the truck's footprint rectangle; 0 inside.
  double FootprintClearance(const Eigen::Vector2d& point) const;
  const ObstacleDetectorParams& Params() const { return params_; }

 private:
  // A sample of a ray: a pixel, read by the byte of its Y in the YUYV frame
  // (its pair's U is at (offset & ~3) + 1, V 2 further), and the body-frame
  // floor point of its centre ray [m], kept apart (read only at a contact).
  struct FloorPoint {
    float x, y;
  };
  struct Ray {
    double azimuth = 0.0;
    double footprint_range = 0.0;      // [m] centre to the footprint's boundary
    double first_visible_range = 0.0;  // [m] own body's edge on the floor
    std::size_t begin = 0, end = 0;    // its samples in sample_offsets_, sample_points_
  };

  struct TeammateShadow {
    Eigen::Vector2d axis{0, 0};  // [m] body frame
    double bearing = 0.0;        // [rad] of the axis
    double half_width = 0.0;     // [rad] the mask disc's angular half-width
    double near = 0.0, far = 0.0;  // [m] ranges of the floor its image covers
  };

  config::RobotConfig self_;
  ObstacleDetectorParams params_;
  YuvLutSegmenter floor_;
  std::vector<Ray> rays_;
  std::vector<std::uint32_t> sample_offsets_;
  std::vector<FloorPoint> sample_points_;
  std::vector<std::optional<double>> ray_distances_;
  std::vector<TeammateShadow> shadows_;  // of the teammates of the current Detect
  std::vector<RayContact> contacts_;     // per ray, where ray_distances_ has a value
  std::vector<std::uint8_t> supported_;  // per ray: a neighbour has a like contact
};

}  // namespace omniform::vision
