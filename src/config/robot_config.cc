#include "omniform/config/robot_config.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace omniform::config {
namespace {

const Range kByte = Range::Closed(0, 255);  // a YUV channel

Pose2 ReadPose(const ConfigNode& n) {
  Pose2 p;
  p.x = n.Double("x_m", p.x);
  p.y = n.Double("y_m", p.y);
  p.theta = n.Angle("theta_deg", p.theta, Range::AngleDegrees());
  return p;
}

}  // namespace

TruckParams ReadTruckParams(const ConfigNode& n, const TruckParams& defaults) {
  TruckParams p = defaults;
  p.length = n.Double("length_m", p.length, Range::Positive());
  p.width = n.Double("width_m", p.width, Range::Positive());
  p.mass = n.Double("mass_kg", p.mass, Range::Positive());
  p.wheelbase = n.Double("wheelbase_m", p.wheelbase, Range::Positive());
  p.max_steering_angle =
      n.Angle("max_steering_deg", p.max_steering_angle, Range::OpenClosed(0, 60));
  p.max_speed = n.Double("max_speed_mps", p.max_speed, Range::Positive());
  p.max_acceleration = n.Double("max_accel_mps2", p.max_acceleration, Range::Positive());
  p.velocity_time_constant =
      n.Double("velocity_time_constant_s", p.velocity_time_constant, Range::NonNegative());
  return p;
}

CameraParams ReadCameraParams(const ConfigNode& n, const CameraParams& defaults) {
  CameraParams p = defaults;
  p.width = n.Int("width_px", p.width, Range::Closed(16, 8192));
  p.height = n.Int("height_px", p.height, Range::Closed(16, 8192));
  p.xi = n.Double("xi", p.xi, Range::NonNegative());
  p.fx = n.Double("fx_px", p.fx, Range::Positive());
  p.fy = n.Double("fy_px", p.fy, Range::Positive());
  p.cx = n.Double("cx_px", p.cx, Range::Any());
  p.cy = n.Double("cy_px", p.cy, Range::Any());
  p.skew = n.Double("skew", p.skew, Range::Any());
  p.distortion = n.Array<4>("distortion", p.distortion, Range::Any());
  p.mount_height = n.Double("mount_height_m", p.mount_height, Range::Positive());
  p.max_elevation = n.Angle("max_elevation_deg", p.max_elevation, Range::Closed(-89, 89));
  return p;
}

CollarParams ReadCollarParams(const ConfigNode& n, const CollarParams& defaults) {
  CollarParams p = defaults;
  p.radius = n.Double("radius_m", p.radius, Range::Positive());
  p.height = n.Double("height_m", p.height, Range::Positive());
  p.band_height = n.Double("band_height_m", p.band_height, Range::Positive());
  if (p.band_height / 2 >= p.height) {
    n.Fail("band_height_m", "expected a band above the floor (band_height_m / 2 < height_m = " +
                                std::to_string(p.height) + "), got " + std::to_string(p.band_height));
  }
  return p;
}

RobotConfig ReadRobotConfig(const ConfigNode& n, const RobotConfig& defaults) {
  RobotConfig r = defaults;
  r.id = n.RequiredInt("id", Range::AtLeast(1));
  // The collar: one colour or two bands, never both (ValidateScenarioConfig
  // checks the names against the palette and the identities against each other).
  const bool single = n.Has("color");
  const bool bands = n.Has("collar_bands");
  if (single && bands) {
    n.Fail("collar_bands", "expected either color (a single-colour collar) or collar_bands (a two-band "
                           "collar), not both");
  }
  if (!single && !bands) {
    n.Fail("color", "required key is missing (expected color: a colour name, or collar_bands: "
                    "[upper, lower], two colour names)");
  }
  r.color = single ? n.RequiredString("color") : std::string();
  r.collar_bands = bands ? n.Strings("collar_bands", 2, 2) : std::vector<std::string>();
  r.start = ReadPose(n.Map("start"));
  r.truck = ReadTruckParams(n.Map("truck"), defaults.truck);
  r.camera = ReadCameraParams(n.Map("camera"), defaults.camera);
  r.collar = ReadCollarParams(n.Map("collar"), defaults.collar);
  return r;
}

ColorConfig ReadColorConfig(const ConfigNode& n) {
  ColorConfig c;
  c.name = n.RequiredString("name");
  c.y = n.IntArray<2>("y", c.y, kByte);
  c.u = n.IntArray<2>("u", c.u, kByte);
  c.v = n.IntArray<2>("v", c.v, kByte);
  const std::array<int, 3> centre{(c.y[0] + c.y[1]) / 2, (c.u[0] + c.u[1]) / 2,
                                  (c.v[0] + c.v[1]) / 2};
  c.yuv = n.IntArray<3>("yuv", centre, kByte);
  return c;
}

std::vector<ColorConfig> DefaultColors() {
  struct Entry {
    const char* name;
    int u, v;
  };
  static const Entry kPalette[] = {{"red", 128, 198},   {"green", 79, 79},   {"blue", 198, 128},
                                   {"yellow", 58, 128}, {"violet", 177, 177}, {"orange", 79, 177},
                                   {"teal", 128, 58},   {"azure", 177, 79}};
  std::vector<ColorConfig> colors;
  for (const Entry& entry : kPalette) {
    ColorConfig c;
    c.name = entry.name;
    c.y = {40, 220};
    c.u = {entry.u - 20, entry.u + 20};
    c.v = {entry.v - 20, entry.v + 20};
    c.yuv = {128, entry.u, entry.v};
    colors.push_back(c);
  }
  return colors;
}

std::string RobotConfig::CollarIdentity() const {
  if (!HasTwoBandCollar()) return color;
  std::string identity = "[";
  for (std::size_t i = 0; i < collar_bands.size(); ++i) identity += (i == 0 ? "" : ", ") + collar_bands[i];
  return identity + "]";
}

double TruckParams::MinTurningRadius() const { return wheelbase / std::tan(max_steering_angle); }

}  // namespace omniform::config
