#include "omniform/sim/omni_renderer.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "omniform/vision/catadioptric_camera.h"
#include "render_scene.h"

namespace omniform::sim {

using render::FloorTexel;
using render::FloorTexelAt;
using render::FloorPose;
using render::Hit;
using render::kBlack;
using render::kInfinity;
using render::Surface;
using render::WorldSurface;
using render::Yuv;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kAzimuthBins = 1024;
constexpr size_t kTableSize = 1 << 20;

uint8_t ClampByte(double value) { return static_cast<uint8_t>(std::clamp(value, 0.0, 255.0)); }

// Every random draw of a frame comes from (seed, robot, tick): the same
// frame whatever order the robots are drawn in.
uint64_t FrameSeed(int seed, int robot, int64_t tick) {
  uint64_t h = 0x9E3779B97F4A7C15ULL * (static_cast<uint64_t>(seed) + 1);
  h ^= static_cast<uint64_t>(robot) * 0xBF58476D1CE4E5B9ULL;
  h ^= static_cast<uint64_t>(tick) * 0x94D049BB133111EBULL;
  return h ^ (h >> 31);
}

// Where a body-frame ray (as stored: float) meets the floor. The tables and
// the reference both use exactly this, so that they agree to the bit.
struct FloorPoint {
  bool near = false, far = false;
  double t = -1.0;
  Eigen::Vector2d body{0, 0};
};

FloorPoint FloorOf(const Eigen::Vector3f& ray, double mount_height) {
  FloorPoint floor;
  const double down = -static_cast<double>(ray.z());
  if (!(down > 0.0)) return floor;
  floor.t = mount_height / down;
  floor.body = Eigen::Vector2d(floor.t * static_cast<double>(ray.x()), floor.t * static_cast<double>(ray.y()));
  floor.near = floor.body.norm() < OmniRenderer::kMaxRange;
  floor.far = !floor.near;
  return floor;
}

// Whether a body-frame ray from the viewpoint meets the robot's own collar
// (a band round the mirror's axis) or chassis top before anything else: the
// eye is inside both footprints, so the ray leaves them rather than enters.
bool SeesOwnBody(const Eigen::Vector3d& ray, const config::RobotConfig& robot) {
  const double h = robot.camera.mount_height;
  const double horizontal = std::hypot(ray.x(), ray.y());
  const double band_low = robot.collar.height - robot.collar.band_height / 2;
  const double band_high = robot.collar.height + robot.collar.band_height / 2;
  if (horizontal > 1e-12) {
    const double z = h + (robot.collar.radius / horizontal) * ray.z();  // where it crosses the collar's radius
    if (z >= band_low && z <= band_high) return true;
  }
  if (ray.z() >= 0.0) return false;
  const double t_top = (h - OmniRenderer::kChassisHeight) / -ray.z();
  return std::abs(t_top * ray.x()) <= robot.truck.length / 2 && std::abs(t_top * ray.y()) <= robot.truck.width / 2;
}

// The azimuth bin of a body-frame azimuth (any real angle).
int AzimuthBin(double azimuth) {
  const double turns = (azimuth + kPi) / (2.0 * kPi);
  const auto bin = static_cast<int64_t>(std::floor((turns - std::floor(turns)) * kAzimuthBins));
  return static_cast<int>(std::clamp<int64_t>(bin, 0, kAzimuthBins - 1));
}

// Brightness and sensor noise on Y, in fixed point: clamp(⌊y · gain_256 /
// 256⌋ + noise, 0, 255) (noise null: y). Written as a 16-bit high multiply
// so that the compiler vectorizes it.
void Luma(const uint8_t* __restrict y, size_t n, int gain_256, const int8_t* __restrict noise,
          uint8_t* __restrict out) {
  if (noise == nullptr) {
    std::copy(y, y + n, out);
    return;
  }
  const auto gain = static_cast<uint16_t>(std::clamp(gain_256, 0, 65535));
  for (size_t i = 0; i < n; ++i) {
    const auto scaled = static_cast<uint16_t>((static_cast<uint32_t>(static_cast<uint16_t>(y[i] << 8)) * gain) >> 16);
    const auto value = static_cast<int16_t>(scaled + noise[i]);
    out[i] = static_cast<uint8_t>(value < 0 ? 0 : (value > 255 ? 255 : value));
  }
}

// 4:2:2 as a frame grabber delivers it: a pair of pixels shares the mean
// chroma; Y through Luma. In blocks, each loop simple enough to vectorize.
void PackYuyv(const uint8_t* y, const uint8_t* u, const uint8_t* v, size_t pixels, int gain_256,
              const int8_t* noise, uint8_t* out) {
  constexpr size_t kBlock = 2048;
  uint8_t luma[kBlock], chroma_u[kBlock / 2], chroma_v[kBlock / 2];
  for (size_t start = 0; start + 1 < pixels; start += kBlock) {
    const size_t n = std::min(kBlock, pixels - start) & ~size_t{1};
    Luma(y + start, n, gain_256, noise == nullptr ? nullptr : noise + start, luma);
    const uint8_t* block_u = u + start;
    const uint8_t* block_v = v + start;
    for (size_t j = 0; j < n / 2; ++j) {
      chroma_u[j] = static_cast<uint8_t>((block_u[2 * j] + block_u[2 * j + 1] + 1) >> 1);
      chroma_v[j] = static_cast<uint8_t>((block_v[2 * j] + block_v[2 * j + 1] + 1) >> 1);
    }
    uint8_t* o = out + 2 * start;
    for (size_t j = 0; j < n / 2; ++j) {
      o[4 * j + 0] = luma[2 * j];
      o[4 * j + 1] = chroma_u[j];
      o[4 * j + 2] = luma[2 * j + 1];
      o[4 * j + 3] = chroma_v[j];
    }
  }
}

}  // namespace

std::string ToString(Corruption corruption) {
  switch (corruption) {
    case Corruption::kNone: return "none";
    case Corruption::kTearing: return "tearing";
    case Corruption::kSnow: return "snow";
    case Corruption::kColorBleeding: return "color_bleeding";
    case Corruption::kLostSync: return "lost_sync";
    case Corruption::kDropped: return "dropped";
  }
  return "invalid";
}

int8_t FrameCorruptionCode(Corruption corruption) {
  using Truth = omniform_msgs::pose_truth_t;
  switch (corruption) {
    case Corruption::kNone: return Truth::FRAME_CLEAN;
    case Corruption::kTearing: return Truth::FRAME_TEARING;
    case Corruption::kSnow: return Truth::FRAME_SNOW;
    case Corruption::kColorBleeding: return Truth::FRAME_COLOR_BLEEDING;
    case Corruption::kLostSync: return Truth::FRAME_LOST_SYNC;
    case Corruption::kDropped: return Truth::FRAME_DROPPED;
  }
  return Truth::FRAME_CLEAN;
}

struct OmniRenderer::Camera {
  explicit Camera(const config::RobotConfig& robot)
      : model(robot.camera), self(robot), width(robot.camera.width), height(robot.camera.height) {}
  size_t pixels() const { return static_cast<size_t>(width) * static_cast<size_t>(height); }

  vision::CatadioptricCamera model;
  config::RobotConfig self;
  int width, height;
  // Per pixel.
  std::vector<uint8_t> kind;              // 0 outside the mirror, 1 scene, 2 own body
  // The scene pixels (kind 1), row-major, as runs of consecutive pixels:
  // those that see the textured floor, and those of one colour (the floor
  // beyond kMaxRange, or above the horizon).
  struct Run {
    int32_t pixel;   // first pixel's index
    int32_t length;
    int32_t first;   // textured: its index in floor_x, floor_y
    Yuv colour;      // plain
  };
  std::vector<Run> textured_runs, plain_runs;
  std::vector<float> floor_x, floor_y;    // body-frame floor point
  // The scene pixels again, by azimuth bin, each bin sorted by
  // tan(elevation), with what the surfaces' ray test needs of each, side by
  // side: its body-frame unit ray (as float), the depth t where it meets the
  // floor (+∞ if it does not) and the z-buffer.
  std::vector<int32_t> bin_start;         // kAzimuthBins + 1
  std::vector<float> entry_tan;
  std::vector<Eigen::Vector3f> entry_ray;
  std::vector<float> entry_floor_depth;
  std::vector<int32_t> entry_pixel;
  std::vector<double> entry_depth;        // this frame's surfaces, valid where entry_stamp == frame
  std::vector<uint32_t> entry_stamp;
  // Frame buffers, reused: the clean image's planes (black where nothing is
  // drawn) and the planes of a corrupted frame.
  std::vector<uint8_t> y, u, v;
  uint32_t frame = 0;
  std::vector<uint8_t> noisy_y, noisy_u, noisy_v;
  std::vector<uint8_t> yuyv;  // BGR output goes through it
};

struct OmniRenderer::StaticSurfaces {
  std::vector<WorldSurface> surfaces;
};

struct OmniRenderer::Scene {
  double eye_x = 0, eye_y = 0, eye_height = 0, theta = 0;
  FloorPose floor{};
  std::vector<Surface> surfaces;
};

OmniRenderer::OmniRenderer(const config::ScenarioConfig& scenario, RendererOptions options)
    : scenario_(scenario), options_(options), obstacles_(std::make_unique<StaticSurfaces>()) {
  for (const config::RobotConfig& robot : scenario.robots) {
    auto camera = std::make_unique<Camera>(robot);
    Camera& c = *camera;
    const size_t pixels = c.pixels();
    c.kind.assign(pixels, 0);
    struct Polar {
      int bin;
      float tan;
      int32_t pixel;
      Eigen::Vector3f ray;
      float floor_depth;
      bool operator<(const Polar& other) const {
        return bin != other.bin ? bin < other.bin : (tan != other.tan ? tan < other.tan : pixel < other.pixel);
      }
    };
    std::vector<Polar> polar;
    for (int row = 0; row < c.height; ++row) {
      for (int col = 0; col < c.width; ++col) {
        const auto ray = c.model.Lift(Eigen::Vector2d(col, row));
        // Beyond the mirror's rim: no image.
        if (!ray || std::asin(std::clamp(ray->z(), -1.0, 1.0)) > robot.camera.max_elevation) continue;
        const size_t index = static_cast<size_t>(row) * static_cast<size_t>(c.width) + static_cast<size_t>(col);
        const Eigen::Vector3f stored = render::StoredRay(*ray);
        const bool own = SeesOwnBody(*ray, robot);
        c.kind[index] = own ? 2 : 1;
        if (own) continue;
        const FloorPoint floor = FloorOf(stored, robot.camera.mount_height);
        const auto pixel = static_cast<int32_t>(index);
        if (floor.near) {
          const auto k = static_cast<int32_t>(c.floor_x.size());
          std::vector<Camera::Run>& runs = c.textured_runs;
          if (!runs.empty() && runs.back().pixel + runs.back().length == pixel) {
            ++runs.back().length;
          } else {
            runs.push_back({pixel, 1, k, {}});
          }
          c.floor_x.push_back(static_cast<float>(floor.body.x()));
          c.floor_y.push_back(static_cast<float>(floor.body.y()));
        } else {
          const Yuv colour = floor.far ? render::kFarFloor : render::kAboveHorizon;
          std::vector<Camera::Run>& runs = c.plain_runs;
          if (!runs.empty() && runs.back().pixel + runs.back().length == pixel && runs.back().colour.y == colour.y) {
            ++runs.back().length;
          } else {
            runs.push_back({pixel, 1, 0, colour});
          }
        }
        // The polar index, from the ray exactly as the ray test sees it.
        const Eigen::Vector3d d = stored.cast<double>();
        const double horizontal = std::hypot(d.x(), d.y());
        const double tan_elevation = horizontal > 1e-12 ? d.z() / horizontal : (d.z() > 0 ? 1e30 : -1e30);
        polar.push_back({AzimuthBin(std::atan2(d.y(), d.x())), static_cast<float>(tan_elevation),
                         static_cast<int32_t>(index), stored,
                         floor.near ? static_cast<float>(floor.t) : std::numeric_limits<float>::infinity()});
      }
    }
    std::sort(polar.begin(), polar.end());
    c.bin_start.assign(kAzimuthBins + 1, 0);
    for (const Polar& entry : polar) ++c.bin_start[static_cast<size_t>(entry.bin) + 1];
    for (int b = 0; b < kAzimuthBins; ++b) c.bin_start[b + 1] += c.bin_start[b];
    for (const Polar& entry : polar) {
      c.entry_tan.push_back(entry.tan);
      c.entry_ray.push_back(entry.ray);
      c.entry_floor_depth.push_back(entry.floor_depth);
      c.entry_pixel.push_back(entry.pixel);
    }
    c.entry_depth.assign(polar.size(), kInfinity);
    c.entry_stamp.assign(polar.size(), 0);
    c.y.assign(pixels, kBlack);
    c.u.assign(pixels, 128);
    c.v.assign(pixels, 128);
    cameras_.push_back(std::move(camera));
  }
  for (const config::ObstacleConfig& o : scenario.obstacles) {
    WorldSurface s;
    s.z1 = o.height;
    s.side = {95, 120, 136};
    s.top = {175, 124, 132};
    switch (o.type) {
      case config::ObstacleType::kBox: s.polygon = render::BoxPolygon(o.x, o.y, o.theta, o.length, o.width); break;
      case config::ObstacleType::kPolygon:
        for (const auto& vertex : o.vertices) s.polygon.emplace_back(vertex[0], vertex[1]);
        break;
      case config::ObstacleType::kDisc:
        s.cylinder = true;
        s.centre = {o.x, o.y};
        s.radius = o.radius;
        break;
      case config::ObstacleType::kWall: {
        const double dx = o.to[0] - o.from[0], dy = o.to[1] - o.from[1];
        s.polygon = render::BoxPolygon((o.from[0] + o.to[0]) / 2, (o.from[1] + o.to[1]) / 2, std::atan2(dy, dx),
                                       std::hypot(dx, dy), o.thickness);
        break;
      }
    }
    obstacles_->surfaces.push_back(std::move(s));
  }
  // Tables of Gaussian noise and of uniform bytes, longer than a frame,
  // read at a random offset each frame: fast, and still uncorrelated from
  // pixel to pixel.
  std::mt19937_64 rng(FrameSeed(scenario.run.seed, 0, -1));
  std::normal_distribution<double> gauss(0.0, scenario.sensing.pixel_noise);
  noise_.resize(kTableSize);
  for (int8_t& n : noise_) n = static_cast<int8_t>(std::clamp(std::lround(gauss(rng)), -127L, 127L));
  snow_.resize(kTableSize);
  for (uint8_t& s : snow_) s = static_cast<uint8_t>(rng() >> 56);
}

OmniRenderer::~OmniRenderer() = default;

OmniRenderer::Scene OmniRenderer::BuildScene(int robot, const SimWorld& world) const {
  Scene scene;
  const TruckState self = world.Truck(robot);
  const config::RobotConfig& me = scenario_.robots.at(static_cast<size_t>(robot - 1));
  scene.eye_x = self.pose.x;
  scene.eye_y = self.pose.y;
  scene.eye_height = me.camera.mount_height;
  scene.theta = self.pose.theta;
  scene.floor = {static_cast<float>(self.pose.x), static_cast<float>(self.pose.y),
                 static_cast<float>(std::cos(self.pose.theta)), static_cast<float>(std::sin(self.pose.theta))};
  auto add = [&](const WorldSurface& surface) {
    Surface seen = render::SeenFrom(surface, scene.eye_x, scene.eye_y, scene.eye_height, scene.theta);
    if (seen.visible && seen.nearest <= kMaxRange) scene.surfaces.push_back(seen);
  };
  for (const WorldSurface& obstacle : obstacles_->surfaces) add(obstacle);
  for (int i = 0; i < world.object_count(); ++i) {
    const config::ObjectConfig& o = scenario_.objects[static_cast<size_t>(i)];
    const ObjectState state = world.Object(i);
    WorldSurface s;
    s.polygon = render::BoxPolygon(state.pose.x, state.pose.y, state.pose.theta, o.length, o.width);
    s.z1 = o.height;
    s.side = {120, 110, 150};
    s.top = {150, 108, 152};
    add(s);
  }
  for (int r = 1; r <= world.robot_count(); ++r) {
    if (r == robot) continue;
    const config::RobotConfig& other = scenario_.robots[static_cast<size_t>(r - 1)];
    const TruckState truck = world.Truck(r);
    WorldSurface chassis;
    chassis.polygon =
        render::BoxPolygon(truck.pose.x, truck.pose.y, truck.pose.theta, other.truck.length, other.truck.width);
    chassis.z1 = kChassisHeight;
    chassis.side = {45, 128, 128};
    chassis.top = {55, 128, 128};
    add(chassis);
    const auto paint = [this](const std::string& name) {
      Yuv colour{128, 128, 128};
      for (const config::ColorConfig& c : scenario_.colors) {
        if (c.name == name) colour = {ClampByte(c.yuv[0]), ClampByte(c.yuv[1]), ClampByte(c.yuv[2])};
      }
      return colour;
    };
    const auto band = [&](double z0, double z1, const std::string& name) {
      WorldSurface collar;
      collar.cylinder = true;
      collar.centre = {truck.pose.x, truck.pose.y};
      collar.radius = other.collar.radius;
      collar.z0 = z0;
      collar.z1 = z1;
      collar.cap = false;
      collar.side = paint(name);
      collar.top = collar.side;
      add(collar);
    };
    const double bottom = other.collar.height - other.collar.band_height / 2;
    const double top = other.collar.height + other.collar.band_height / 2;
    if (other.HasTwoBandCollar()) {
      // The collar's cylinder split at its centre height (config::CollarParams):
      // upper band collar_bands[0], lower band collar_bands[1].
      band(other.collar.height, top, other.collar_bands.at(0));
      band(bottom, other.collar.height, other.collar_bands.at(1));
    } else {
      band(bottom, top, other.color);
    }
  }
  return scene;
}

void OmniRenderer::Shade(Camera& camera, const Scene& scene) const {
  // The floor: a rigid transform and a texture lookup per pixel, in
  // blocks the compiler vectorizes.
  constexpr int32_t kBlock = 1024;
  uint8_t block_y[kBlock], block_u[kBlock], block_v[kBlock];
  const FloorPose pose = scene.floor;
  for (const Camera::Run& run : camera.textured_runs) {
    const float* fx = camera.floor_x.data() + run.first;
    const float* fy = camera.floor_y.data() + run.first;
    for (int32_t begin = 0; begin < run.length; begin += kBlock) {
      const int32_t n = std::min(kBlock, run.length - begin);
      for (int32_t j = 0; j < n; ++j) {
        const FloorTexel texel = FloorTexelAt(fx[begin + j], fy[begin + j], pose);
        block_y[j] = static_cast<uint8_t>(render::TexelY(texel));
        block_u[j] = static_cast<uint8_t>(render::TexelU(texel));
        block_v[j] = static_cast<uint8_t>(render::TexelV(texel));
      }
      const size_t pixel = static_cast<size_t>(run.pixel) + static_cast<size_t>(begin);
      std::copy(block_y, block_y + n, camera.y.data() + pixel);
      std::copy(block_u, block_u + n, camera.u.data() + pixel);
      std::copy(block_v, block_v + n, camera.v.data() + pixel);
    }
  }
  for (const Camera::Run& run : camera.plain_runs) {
    const auto pixel = static_cast<size_t>(run.pixel);
    std::fill_n(camera.y.data() + pixel, run.length, run.colour.y);
    std::fill_n(camera.u.data() + pixel, run.length, run.colour.u);
    std::fill_n(camera.v.data() + pixel, run.length, run.colour.v);
  }
  // Surfaces: the exact ray test on the pixels whose rays can meet each,
  // nearest first by the z-buffer (the floor's depth where no surface was).
  if (++camera.frame == 0) {
    std::fill(camera.entry_stamp.begin(), camera.entry_stamp.end(), 0u);
    camera.frame = 1;
  }
  const uint32_t frame = camera.frame;
  const double h = scene.eye_height;
  uint8_t* out_y = camera.y.data();
  uint8_t* out_u = camera.u.data();
  uint8_t* out_v = camera.v.data();
  const float* tans = camera.entry_tan.data();
  for (const Surface& s : scene.surfaces) {
    int bin_first = 0, bin_count = kAzimuthBins;
    if (!s.everywhere && s.azimuth_high - s.azimuth_low < 2.0 * kPi) {
      bin_first = AzimuthBin(s.azimuth_low);
      bin_count = std::min(kAzimuthBins, (AzimuthBin(s.azimuth_high) - bin_first + kAzimuthBins) % kAzimuthBins + 1);
    }
    const auto tan_low = static_cast<float>(s.tan_low);
    for (int b = 0; b < bin_count; ++b) {
      const size_t bin = static_cast<size_t>((bin_first + b) % kAzimuthBins);
      const float* end = tans + camera.bin_start[bin + 1];
      for (const float* p = std::lower_bound(tans + camera.bin_start[bin], end, tan_low); p != end; ++p) {
        if (static_cast<double>(*p) > s.tan_high) break;
        const auto entry = static_cast<size_t>(p - tans);
        const Hit hit = render::Intersect(camera.entry_ray[entry].cast<double>(), h, s);
        if (!(hit.t < kInfinity)) continue;
        const double current = camera.entry_stamp[entry] == frame
                                   ? camera.entry_depth[entry]
                                   : static_cast<double>(camera.entry_floor_depth[entry]);
        if (hit.t < current) {
          camera.entry_depth[entry] = hit.t;
          camera.entry_stamp[entry] = frame;
          const auto index = static_cast<size_t>(camera.entry_pixel[entry]);
          out_y[index] = hit.colour.y;
          out_u[index] = hit.colour.u;
          out_v[index] = hit.colour.v;
        }
      }
    }
  }
}

void OmniRenderer::ShadeExhaustive(Camera& camera, const Scene& scene) const {
  // The reference a per-pixel ray caster computes: lift every pixel, test
  // the floor and every surface, keep the nearest. No tables, no culling.
  for (int row = 0; row < camera.height; ++row) {
    for (int col = 0; col < camera.width; ++col) {
      const size_t index = static_cast<size_t>(row) * static_cast<size_t>(camera.width) + static_cast<size_t>(col);
      if (camera.kind[index] != 1) continue;  // outside the mirror or own body: stays black
      const auto lifted = camera.model.Lift(Eigen::Vector2d(col, row));
      if (!lifted) continue;
      const Eigen::Vector3f body = render::StoredRay(*lifted);
      double best = kInfinity;
      Yuv colour = render::kAboveHorizon;
      const FloorPoint floor = FloorOf(body, scene.eye_height);
      if (floor.near) {
        const FloorTexel texel =
            FloorTexelAt(static_cast<float>(floor.body.x()), static_cast<float>(floor.body.y()), scene.floor);
        colour = {static_cast<uint8_t>(render::TexelY(texel)), static_cast<uint8_t>(render::TexelU(texel)),
                  static_cast<uint8_t>(render::TexelV(texel))};
        best = static_cast<double>(static_cast<float>(floor.t));  // the fast path's floor depth is float
      } else if (floor.far) {
        colour = render::kFarFloor;
      }
      const Eigen::Vector3d ray = body.cast<double>();
      for (const Surface& s : scene.surfaces) {
        const Hit hit = render::Intersect(ray, scene.eye_height, s);
        if (hit.t < best) {
          best = hit.t;
          colour = hit.colour;
        }
      }
      camera.y[index] = colour.y;
      camera.u[index] = colour.u;
      camera.v[index] = colour.v;
    }
  }
}

void OmniRenderer::Draw(Camera& camera, const Scene& scene) const {
  if (options_.exhaustive) {
    ShadeExhaustive(camera, scene);
  } else {
    Shade(camera, scene);
  }
}

void OmniRenderer::RenderYuv(int robot, const SimWorld& world, cv::Mat* yuv) {
  Camera& camera = *cameras_.at(static_cast<size_t>(robot - 1));
  Draw(camera, BuildScene(robot, world));
  const cv::Mat planes[3] = {cv::Mat(camera.height, camera.width, CV_8UC1, camera.y.data()),
                             cv::Mat(camera.height, camera.width, CV_8UC1, camera.u.data()),
                             cv::Mat(camera.height, camera.width, CV_8UC1, camera.v.data())};
  cv::merge(planes, 3, *yuv);
}

Corruption OmniRenderer::CorruptionOf(int robot, int64_t tick) const {
  if (options_.clean) return Corruption::kNone;
  // A stream of its own, so that the decision does not depend on the image.
  std::mt19937_64 rng(FrameSeed(scenario_.run.seed, robot, tick) ^ 0xC0FFEEULL);
  if (std::uniform_real_distribution<double>(0.0, 1.0)(rng) >= scenario_.sensing.corruption_fraction) {
    return Corruption::kNone;
  }
  return static_cast<Corruption>(1 + rng() % 5);
}

void OmniRenderer::Corrupt(Corruption corruption, std::mt19937_64& rng, Camera& camera) const {
  const int width = camera.width, height = camera.height;
  const size_t row_bytes = static_cast<size_t>(width);
  uint8_t* planes[3] = {camera.noisy_y.data(), camera.noisy_u.data(), camera.noisy_v.data()};
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  switch (corruption) {
    case Corruption::kTearing: {  // the lower part shifted sideways
      const int from = height / 4 + static_cast<int>(rng() % static_cast<uint64_t>(height / 2));
      const int shift = 20 + static_cast<int>(rng() % 80);
      for (uint8_t* plane : planes) {
        for (int row = from; row < height; ++row) {
          uint8_t* line = plane + static_cast<size_t>(row) * row_bytes;
          std::rotate(line, line + (width - shift % width), line + width);
        }
      }
      break;
    }
    case Corruption::kSnow: {
      const double density = 0.05 + 0.10 * unit(rng);
      const size_t pixels = camera.pixels();
      const size_t span = snow_.size() > pixels ? snow_.size() - pixels : 1;
      const uint8_t* where = snow_.data() + static_cast<size_t>(rng() % span);
      const uint8_t* level = snow_.data() + static_cast<size_t>(rng() % span);
      const int threshold = static_cast<int>(std::lround(density * 256.0));
      for (size_t i = 0; i < pixels; ++i) {
        if (where[i] >= threshold) continue;
        planes[0][i] = static_cast<uint8_t>(180 + (75 * level[i] + 127) / 255);
        planes[1][i] = 128;
        planes[2][i] = 128;
      }
      break;
    }
    case Corruption::kColorBleeding: {  // chroma smeared sideways and saturated
      const int shift = 20 + static_cast<int>(rng() % 40);
      uint8_t boost[256];
      for (int value = 0; value < 256; ++value) boost[value] = ClampByte(1.5 * (value - 128) + 128);
      for (int p = 1; p < 3; ++p) {
        for (int row = 0; row < height; ++row) {
          uint8_t* line = planes[p] + static_cast<size_t>(row) * row_bytes;
          for (int col = width - 1; col >= 0; --col) line[col] = boost[line[std::max(0, col - shift)]];
        }
      }
      break;
    }
    case Corruption::kLostSync: {  // the picture rolled vertically, with a black bar
      const int roll = 40 + static_cast<int>(rng() % static_cast<uint64_t>(height / 2));
      const int bar = std::min(roll, 12);
      const uint8_t fill[3] = {kBlack, 128, 128};
      for (int p = 0; p < 3; ++p) {
        uint8_t* plane = planes[p];
        std::rotate(plane, plane + static_cast<size_t>(height - roll % height) * row_bytes,
                    plane + static_cast<size_t>(height) * row_bytes);
        std::fill(plane + static_cast<size_t>(roll - bar) * row_bytes, plane + static_cast<size_t>(roll) * row_bytes,
                  fill[p]);
      }
      break;
    }
    default: break;
  }
}

RenderResult OmniRenderer::Render(int robot, const SimWorld& world, int64_t tick, omniform_msgs::frame_t* frame) {
  Camera& camera = *cameras_.at(static_cast<size_t>(robot - 1));
  const size_t pixels = camera.pixels();
  RenderResult result;
  result.corruption = CorruptionOf(robot, tick);
  frame->width = camera.width;
  frame->height = camera.height;
  frame->camera_id = 0;
  frame->format = options_.bgr ? omniform_msgs::frame_t::FORMAT_BGR : omniform_msgs::frame_t::FORMAT_YUYV;
  if (result.dropped()) {
    frame->size = 0;
    frame->data.clear();
    return result;
  }
  Draw(camera, BuildScene(robot, world));
  // YUYV straight into the message, unless BGR is wanted.
  uint8_t* yuyv = nullptr;
  if (options_.bgr) {
    camera.yuyv.resize(pixels * 2);
    yuyv = camera.yuyv.data();
  } else {
    frame->data.resize(pixels * 2);
    yuyv = frame->data.data();
  }
  if (options_.clean) {
    PackYuyv(camera.y.data(), camera.u.data(), camera.v.data(), pixels, 256, nullptr, yuyv);
  } else {
    // Brightness of this frame, then sensor noise, on Y (everywhere, as a
    // sensor's: the black outside the mirror is noisy too).
    std::mt19937_64 rng(FrameSeed(scenario_.run.seed, robot, tick));
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const double gain = 1.0 + scenario_.sensing.brightness_variation * (2.0 * unit(rng) - 1.0);
    const int gain_256 = static_cast<int>(std::lround(256.0 * gain));
    const size_t span = noise_.size() > pixels ? noise_.size() - pixels : 1;
    const int8_t* noise = noise_.data() + static_cast<size_t>(rng() % span);
    if (result.corruption == Corruption::kNone) {
      PackYuyv(camera.y.data(), camera.u.data(), camera.v.data(), pixels, gain_256, noise, yuyv);
    } else {
      camera.noisy_y.resize(pixels);
      Luma(camera.y.data(), pixels, gain_256, noise, camera.noisy_y.data());
      camera.noisy_u = camera.u;
      camera.noisy_v = camera.v;
      Corrupt(result.corruption, rng, camera);
      PackYuyv(camera.noisy_y.data(), camera.noisy_u.data(), camera.noisy_v.data(), pixels, 256, nullptr, yuyv);
    }
  }
  if (options_.bgr) {
    const cv::Mat packed(camera.height, camera.width, CV_8UC2, camera.yuyv.data());
    cv::Mat bgr;
    cv::cvtColor(packed, bgr, cv::COLOR_YUV2BGR_YUYV);
    frame->data.assign(bgr.data, bgr.data + bgr.total() * bgr.elemSize());
  }
  frame->size = static_cast<int32_t>(frame->data.size());
  return result;
}

}  // namespace omniform::sim
