#pragma once
// A robot of a scenario: truck, camera, collar, start pose; collar colours.
// Units: metres, seconds, radians, kilograms (the YAML spells the unit in
// each key; angles there are in degrees). Keys: configs/README.md.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "omniform/config/config_node.h"

namespace omniform::config {

/// A Clodbuster-like car-like truck (DESIGN.md, "Simulator").
struct TruckParams {
  double length = 0.5;                    ///< [m] chassis footprint
  double width = 0.3;                     ///< [m]
  double mass = 3.0;                      ///< [kg]
  double wheelbase = 0.33;                ///< [m] front to rear axle
  double max_steering_angle = 0.5235988;  ///< [rad] (30°), in (0, 60°]
  double max_speed = 1.0;                 ///< [m/s]
  double max_acceleration = 1.0;          ///< [m/s²]
  double velocity_time_constant = 0.15;   ///< [s] first-order response of v to the command

  /// [m] wheelbase / tan(max_steering_angle): |v / ω| may not fall below it.
  double MinTurningRadius() const;
};

/// A single-viewpoint catadioptric camera in the unified projection model
/// with cv::omnidir's calibration: K = [fx skew cx; 0 fy cy], D = [k1 k2 p1 p2], ξ.
struct CameraParams {
  int width = 640;                          ///< [px]
  int height = 480;                         ///< [px]
  double xi = 1.0;                          ///< ξ of the unified model (1 = parabolic mirror)
  double fx = 180.0;                        ///< [px]
  double fy = 180.0;                        ///< [px]
  double cx = 320.0;                        ///< [px]
  double cy = 240.0;                        ///< [px]
  double skew = 0.0;                        ///< K(0,1), cv::omnidir's `s`
  std::array<double, 4> distortion{};       ///< k1, k2, p1, p2
  double mount_height = 0.40;               ///< [m] single viewpoint above the floor
  double max_elevation = 0.3490659;         ///< [rad] the mirror's rim: highest ray above the horizon (20°)
};

/// The coloured collar a robot wears so that teammates can see it. A
/// two-band collar (RobotConfig::collar_bands) has the same extent, split at
/// `height`: its upper band spans [height, height + band_height / 2], its
/// lower band [height − band_height / 2, height].
struct CollarParams {
  double radius = 0.10;       ///< [m]
  double height = 0.20;       ///< [m] height of the collar's centre above the floor
  double band_height = 0.10;  ///< [m] vertical extent of the coloured band, centred at `height`
};

struct Pose2 {
  double x = 0.0;      ///< [m]
  double y = 0.0;      ///< [m]
  double theta = 0.0;  ///< [rad]
};

/// A robot's identity is its collar: one colour (`color`) or an ordered
/// pair of colours (`collar_bands`), exactly one of the two. With 8 colours,
/// two-band collars give up to 56 identities (DESIGN.md, "Vision").
struct RobotConfig {
  int id = 0;                 ///< 1..n; robot 1 is the lead robot R_1
  std::string color;          ///< single-colour collar: name of an entry of ScenarioConfig::colors; else empty
  /// Two-band collar: {upper band, lower band}, two distinct names of
  /// ScenarioConfig::colors; empty for a single-colour collar.
  std::vector<std::string> collar_bands;
  Pose2 start;                ///< pose in the world frame at t = 0
  TruckParams truck;          ///< the top-level `truck`, overridden per robot
  CameraParams camera;        ///< the top-level `camera`, overridden per robot
  CollarParams collar;        ///< the top-level `collar`, overridden per robot

  bool HasTwoBandCollar() const { return !collar_bands.empty(); }
  /// The identity as the YAML spells it, for messages: `red` or `[red, green]`.
  std::string CollarIdentity() const;
};

/// A collar colour for the YUV look-up-table segmenter: a pixel belongs to it
/// when each channel lies in its closed interval. At most kMaxColors.
struct ColorConfig {
  std::string name;
  std::array<int, 2> y{0, 255};  ///< [min, max] of Y, 0..255
  std::array<int, 2> u{0, 255};  ///< [min, max] of U
  std::array<int, 2> v{0, 255};  ///< [min, max] of V
  std::array<int, 3> yuv{};      ///< colour the renderer paints (default: centre of the box)
};
inline constexpr int kMaxColors = 8;

/// Reads a `truck` map over `defaults` (absent keys keep the default).
TruckParams ReadTruckParams(const ConfigNode& node, const TruckParams& defaults = {});
/// Reads a `camera` map over `defaults`.
CameraParams ReadCameraParams(const ConfigNode& node, const CameraParams& defaults = {});
/// Reads a `collar` map over `defaults`.
CollarParams ReadCollarParams(const ConfigNode& node, const CollarParams& defaults = {});
/// Reads one entry of `robots`; truck, camera and collar start from `defaults`.
RobotConfig ReadRobotConfig(const ConfigNode& node, const RobotConfig& defaults);
/// Reads one entry of `colors`.
ColorConfig ReadColorConfig(const ConfigNode& node);
/// The palette used when a scenario has no `colors`: eight colours well apart
/// on the UV plane (red, green, blue, yellow, violet, orange, teal, azure).
std::vector<ColorConfig> DefaultColors();

}  // namespace omniform::config
