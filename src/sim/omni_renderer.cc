#include "omniform/sim/omni_renderer.h"

#include <opencv2/imgproc.hpp>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "omniform/vision/catadioptric_camera.h"
#include "omniform/target_clones.h"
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
// 256⌋ + noise, 0, 255) (noise null: y), computed as the high half of the
// 16-bit product (y · 256) · gain_256, plus the noise in 16-bit wrapping
// arithmetic, clamped: exactly what the SSE2 path's pmulhuw, paddw and
// packuswb do, so that the two agree on every input.
inline uint8_t LumaOf(uint8_t y, uint16_t gain, int8_t noise) {
  const auto scaled = static_cast<uint16_t>((static_cast<uint32_t>(static_cast<uint16_t>(y << 8)) * gain) >> 16);
  const auto value = static_cast<int16_t>(scaled + noise);
  return static_cast<uint8_t>(value < 0 ? 0 : (value > 255 ? 255 : value));
}

uint16_t LumaGain(int gain_256) { return static_cast<uint16_t>(std::clamp(gain_256, 0, 65535)); }

#if defined(__SSE2__)
// Luma of 16 pixels.
inline __m128i Luma16(__m128i y, __m128i gain, const int8_t* noise) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i n = _mm_loadu_si128(reinterpret_cast<const __m128i*>(noise));
  const __m128i low = _mm_add_epi16(_mm_mulhi_epu16(_mm_unpacklo_epi8(zero, y), gain),
                                    _mm_srai_epi16(_mm_unpacklo_epi8(n, n), 8));
  const __m128i high = _mm_add_epi16(_mm_mulhi_epu16(_mm_unpackhi_epi8(zero, y), gain),
                                     _mm_srai_epi16(_mm_unpackhi_epi8(n, n), 8));
  return _mm_packus_epi16(low, high);
}
#endif

void Luma(const uint8_t* __restrict y, size_t n, int gain_256, const int8_t* __restrict noise,
          uint8_t* __restrict out) {
  if (noise == nullptr) {
    std::copy(y, y + n, out);
    return;
  }
  const uint16_t gain = LumaGain(gain_256);
  size_t i = 0;
#if defined(__SSE2__)
  const __m128i gains = _mm_set1_epi16(static_cast<int16_t>(gain));
  for (; i + 16 <= n; i += 16) {
    const __m128i luma = Luma16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(y + i)), gains, noise + i);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i), luma);
  }
#endif
  for (; i < n; ++i) out[i] = LumaOf(y[i], gain, noise[i]);
}

// 4:2:2 as a frame grabber delivers it: a pair of pixels shares the mean
// chroma, rounded up ((a + b + 1) / 2, pavgw's rounding); Y through Luma
// (noise null: Y as it is). An odd last pixel is not written.
void PackYuyv(const uint8_t* y, const uint8_t* u, const uint8_t* v, size_t pixels, int gain_256,
              const int8_t* noise, uint8_t* out) {
  const size_t end = pixels & ~size_t{1};
  const uint16_t gain = LumaGain(gain_256);
  size_t i = 0;
#if defined(__SSE2__)
  // 16 pixels (8 pairs) a step: each pair's two Y and mean U, V as the
  // 16-bit words (Y0 | U << 8) and (Y1 | V << 8), interleaved.
  const __m128i gains = _mm_set1_epi16(static_cast<int16_t>(gain));
  const __m128i low_byte = _mm_set1_epi16(0x00FF);
  const auto load = [](const uint8_t* p) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p)); };
  for (; i + 16 <= end; i += 16) {
    const __m128i luma = noise == nullptr ? load(y + i) : Luma16(load(y + i), gains, noise + i);
    const __m128i us = load(u + i), vs = load(v + i);
    const __m128i mean_u = _mm_avg_epu16(_mm_and_si128(us, low_byte), _mm_srli_epi16(us, 8));
    const __m128i mean_v = _mm_avg_epu16(_mm_and_si128(vs, low_byte), _mm_srli_epi16(vs, 8));
    const __m128i first = _mm_or_si128(_mm_and_si128(luma, low_byte), _mm_slli_epi16(mean_u, 8));
    const __m128i second = _mm_or_si128(_mm_srli_epi16(luma, 8), _mm_slli_epi16(mean_v, 8));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * i), _mm_unpacklo_epi16(first, second));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * i + 16), _mm_unpackhi_epi16(first, second));
  }
#endif
  for (; i < end; i += 2) {
    uint8_t* o = out + 2 * i;
    o[0] = noise == nullptr ? y[i] : LumaOf(y[i], gain, noise[i]);
    o[1] = static_cast<uint8_t>((u[i] + u[i + 1] + 1) >> 1);
    o[2] = noise == nullptr ? y[i + 1] : LumaOf(y[i + 1], gain, noise[i + 1]);
    o[3] = static_cast<uint8_t>((v[i] + v[i + 1] + 1) >> 1);
  }
}

// The floor's texels of n body-frame floor points, written straight into
// the planes. Branch-free, so the compiler vectorizes it; built for AVX2
// too (chosen at run time where the CPU has it): the same IEEE float
// operations per lane, 8 lanes instead of 4 (no FMA: -ffp-contract=off).
OMNIFORM_TARGET_CLONES("arch=x86-64-v4", "avx2", "default")
void ShadeFloor(const float* __restrict floor_x, const float* __restrict floor_y, int32_t n, FloorPose pose,
                uint8_t* __restrict y, uint8_t* __restrict u, uint8_t* __restrict v) {
  for (int32_t j = 0; j < n; ++j) {
    const FloorTexel texel = FloorTexelAt(floor_x[j], floor_y[j], pose);
    y[j] = static_cast<uint8_t>(render::TexelY(texel));
    u[j] = static_cast<uint8_t>(render::TexelU(texel));
    v[j] = static_cast<uint8_t>(render::TexelV(texel));
  }
}

// `data` (n bytes) rotated right by k < n: data[(j + k) % n] = old data[j]
// (std::rotate(data, data + n − k, data + n), by two copies through
// `scratch` of n bytes).
void RotateRight(uint8_t* data, size_t n, size_t k, uint8_t* scratch) {
  if (k == 0) return;
  std::copy(data, data + n, scratch);
  std::copy(scratch + (n - k), scratch + n, data);
  std::copy(scratch, scratch + (n - k), data + k);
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

// What a camera's geometry fixes: which pixels see what, as tables built
// once. Robots whose cameras and own bodies are alike (the usual team) share
// one: built once, and one copy in the cache for all their frames.
struct OmniRenderer::CameraTables {
  explicit CameraTables(const config::RobotConfig& robot);
  size_t pixels() const { return static_cast<size_t>(width) * static_cast<size_t>(height); }
  // Whether `robot`'s tables are these (the fields the tables depend on).
  bool Fits(const config::RobotConfig& robot) const;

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
  // side: its body-frame unit ray (as float, one array per coordinate, each
  // padded with render::kRayLanes − 1 zeros for the batched ray test) and
  // the depth t where it meets the floor (+∞ if it does not).
  std::vector<int32_t> bin_start;         // kAzimuthBins + 1
  size_t largest_bin = 0;
  std::vector<float> entry_tan;
  std::vector<float> entry_x, entry_y, entry_z;
  std::vector<float> entry_floor_depth;
  std::vector<int32_t> entry_pixel;
};

struct OmniRenderer::Camera {
  explicit Camera(std::shared_ptr<const CameraTables> shared)
      : tables(std::move(shared)), width(tables->width), height(tables->height) {}
  size_t pixels() const { return tables->pixels(); }

  std::shared_ptr<const CameraTables> tables;
  int width, height;
  // The z-buffer of this frame's surfaces, per entry of the tables: valid
  // where entry_stamp == frame, else the floor's depth.
  std::vector<double> entry_depth;
  std::vector<uint32_t> entry_stamp;
  uint32_t frame = 0;
  // One bin's batched ray test.
  std::vector<double> hit_t;
  std::vector<int8_t> hit_face;
  // Frame buffers, reused: the clean image's planes (black where nothing is
  // drawn) and the planes of a corrupted frame.
  std::vector<uint8_t> y, u, v;
  std::vector<uint8_t> noisy_y, noisy_u, noisy_v;
  std::vector<uint8_t> yuyv;  // BGR output goes through it
  std::vector<uint8_t> scratch;  // a corruption's working copy
};

bool OmniRenderer::CameraTables::Fits(const config::RobotConfig& robot) const {
  const config::CameraParams& a = self.camera;
  const config::CameraParams& b = robot.camera;
  return a.width == b.width && a.height == b.height && a.xi == b.xi && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.skew == b.skew && a.distortion == b.distortion &&
         a.mount_height == b.mount_height && a.max_elevation == b.max_elevation &&
         self.truck.length == robot.truck.length && self.truck.width == robot.truck.width &&
         self.collar.radius == robot.collar.radius && self.collar.height == robot.collar.height &&
         self.collar.band_height == robot.collar.band_height;
}

OmniRenderer::CameraTables::CameraTables(const config::RobotConfig& robot)
    : model(robot.camera), self(robot), width(robot.camera.width), height(robot.camera.height) {
  kind.assign(pixels(), 0);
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
  for (int row = 0; row < height; ++row) {
    for (int col = 0; col < width; ++col) {
      const auto ray = model.Lift(Eigen::Vector2d(col, row));
      // Beyond the mirror's rim: no image.
      if (!ray || std::asin(std::clamp(ray->z(), -1.0, 1.0)) > robot.camera.max_elevation) continue;
      const size_t index = static_cast<size_t>(row) * static_cast<size_t>(width) + static_cast<size_t>(col);
      const Eigen::Vector3f stored = render::StoredRay(*ray);
      const bool own = SeesOwnBody(*ray, robot);
      kind[index] = own ? 2 : 1;
      if (own) continue;
      const FloorPoint floor = FloorOf(stored, robot.camera.mount_height);
      const auto pixel = static_cast<int32_t>(index);
      if (floor.near) {
        const auto k = static_cast<int32_t>(floor_x.size());
        if (!textured_runs.empty() && textured_runs.back().pixel + textured_runs.back().length == pixel) {
          ++textured_runs.back().length;
        } else {
          textured_runs.push_back({pixel, 1, k, {}});
        }
        floor_x.push_back(static_cast<float>(floor.body.x()));
        floor_y.push_back(static_cast<float>(floor.body.y()));
      } else {
        const Yuv colour = floor.far ? render::kFarFloor : render::kAboveHorizon;
        if (!plain_runs.empty() && plain_runs.back().pixel + plain_runs.back().length == pixel &&
            plain_runs.back().colour.y == colour.y) {
          ++plain_runs.back().length;
        } else {
          plain_runs.push_back({pixel, 1, 0, colour});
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
  bin_start.assign(kAzimuthBins + 1, 0);
  for (const Polar& entry : polar) ++bin_start[static_cast<size_t>(entry.bin) + 1];
  for (size_t b = 0; b < static_cast<size_t>(kAzimuthBins); ++b) {
    largest_bin = std::max(largest_bin, static_cast<size_t>(bin_start[b + 1]));
    bin_start[b + 1] += bin_start[b];
  }
  const size_t padded = polar.size() + render::kRayLanes - 1;
  entry_tan.reserve(polar.size());
  entry_x.reserve(padded);
  entry_y.reserve(padded);
  entry_z.reserve(padded);
  entry_floor_depth.reserve(polar.size());
  entry_pixel.reserve(polar.size());
  for (const Polar& entry : polar) {
    entry_tan.push_back(entry.tan);
    entry_x.push_back(entry.ray.x());
    entry_y.push_back(entry.ray.y());
    entry_z.push_back(entry.ray.z());
    entry_floor_depth.push_back(entry.floor_depth);
    entry_pixel.push_back(entry.pixel);
  }
  entry_x.resize(padded, 0.0f);
  entry_y.resize(padded, 0.0f);
  entry_z.resize(padded, 0.0f);
}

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
  std::vector<std::shared_ptr<const CameraTables>> built;
  for (const config::RobotConfig& robot : scenario.robots) {
    std::shared_ptr<const CameraTables> tables;
    for (const auto& candidate : built) {
      if (candidate->Fits(robot)) tables = candidate;
    }
    if (!tables) {
      tables = std::make_shared<const CameraTables>(robot);
      built.push_back(tables);
    }
    auto camera = std::make_unique<Camera>(tables);
    Camera& c = *camera;
    const size_t pixels = c.pixels();
    c.entry_depth.assign(tables->entry_tan.size(), kInfinity);
    c.entry_stamp.assign(tables->entry_tan.size(), 0);
    c.hit_t.resize(tables->largest_bin + render::kRayLanes - 1);
    c.hit_face.resize(tables->largest_bin + render::kRayLanes - 1);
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
  const CameraTables& tables = *camera.tables;
  // The floor: a rigid transform and a texture lookup per pixel.
  const FloorPose pose = scene.floor;
  for (const CameraTables::Run& run : tables.textured_runs) {
    const auto pixel = static_cast<size_t>(run.pixel);
    const auto first = static_cast<size_t>(run.first);
    ShadeFloor(tables.floor_x.data() + first, tables.floor_y.data() + first, run.length, pose,
               camera.y.data() + pixel, camera.u.data() + pixel, camera.v.data() + pixel);
  }
  for (const CameraTables::Run& run : tables.plain_runs) {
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
  const auto keep_nearest = [&](size_t entry, double t, Yuv colour) {
    const double current = camera.entry_stamp[entry] == frame ? camera.entry_depth[entry]
                                                              : static_cast<double>(tables.entry_floor_depth[entry]);
    if (t < current) {
      camera.entry_depth[entry] = t;
      camera.entry_stamp[entry] = frame;
      const auto index = static_cast<size_t>(tables.entry_pixel[entry]);
      out_y[index] = colour.y;
      out_u[index] = colour.u;
      out_v[index] = colour.v;
    }
  };
  const float* tans = tables.entry_tan.data();
  for (const Surface& s : scene.surfaces) {
    int bin_first = 0, bin_count = kAzimuthBins;
    if (!s.everywhere && s.azimuth_high - s.azimuth_low < 2.0 * kPi) {
      bin_first = AzimuthBin(s.azimuth_low);
      bin_count = std::min(kAzimuthBins, (AzimuthBin(s.azimuth_high) - bin_first + kAzimuthBins) % kAzimuthBins + 1);
    }
    const auto tan_low = static_cast<float>(s.tan_low);
    const double tan_high = s.tan_high;
    for (int b = 0; b < bin_count; ++b) {
      // The bin's entries with tan(elevation) in [tan_low, tan_high].
      const size_t bin = static_cast<size_t>((bin_first + b) % kAzimuthBins);
      const float* end = tans + tables.bin_start[bin + 1];
      const float* low = std::lower_bound(tans + tables.bin_start[bin], end, tan_low);
      const float* high = std::upper_bound(low, end, tan_high,
                                           [](double tan, float entry) { return tan < static_cast<double>(entry); });
      const auto first = static_cast<size_t>(low - tans);
      const auto n = static_cast<int>(high - low);
      if (s.cylinder) {
        for (size_t entry = first; entry < first + static_cast<size_t>(n); ++entry) {
          const Eigen::Vector3d ray(static_cast<double>(tables.entry_x[entry]), static_cast<double>(tables.entry_y[entry]),
                                    static_cast<double>(tables.entry_z[entry]));
          const Hit hit = render::Intersect(ray, h, s);
          if (hit.t < kInfinity) keep_nearest(entry, hit.t, hit.colour);
        }
        continue;
      }
      if (n == 0) continue;
      render::IntersectPrism(tables.entry_x.data() + first, tables.entry_y.data() + first, tables.entry_z.data() + first,
                             n, h, s, camera.hit_t.data(), camera.hit_face.data());
      for (int j = 0; j < n; ++j) {
        const int8_t face = camera.hit_face[static_cast<size_t>(j)];
        if (face != render::kNoFace) {
          keep_nearest(first + static_cast<size_t>(j), camera.hit_t[static_cast<size_t>(j)], render::PrismFaceColour(s, face));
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
      if (camera.tables->kind[index] != 1) continue;  // outside the mirror or own body: stays black
      const auto lifted = camera.tables->model.Lift(Eigen::Vector2d(col, row));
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
  camera.scratch.resize(camera.pixels());
  uint8_t* __restrict scratch = camera.scratch.data();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  switch (corruption) {
    case Corruption::kTearing: {  // the lower part shifted sideways
      const int from = height / 4 + static_cast<int>(rng() % static_cast<uint64_t>(height / 2));
      const int shift = 20 + static_cast<int>(rng() % 80);
      for (uint8_t* plane : planes) {
        for (int row = from; row < height; ++row) RotateRight(plane + static_cast<size_t>(row) * row_bytes, row_bytes,
                                                              static_cast<size_t>(shift % width), scratch);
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
      // Branch-free (the specks fall at random): every byte is written.
      uint8_t* __restrict y = planes[0];
      uint8_t* __restrict u = planes[1];
      uint8_t* __restrict v = planes[2];
      for (size_t i = 0; i < pixels; ++i) {
        const bool speck = where[i] < threshold;
        y[i] = speck ? static_cast<uint8_t>(180 + (75 * level[i] + 127) / 255) : y[i];
        u[i] = speck ? uint8_t{128} : u[i];
        v[i] = speck ? uint8_t{128} : v[i];
      }
      break;
    }
    case Corruption::kColorBleeding: {  // chroma smeared sideways and saturated
      // Each row's chroma: new[col] = boost(old[max(0, col − shift)]), with
      // boost(c) = clamp(1.5 (c − 128) + 128) truncated, i.e. clamp(⌊(3c − 128) / 2⌋).
      const int shift = std::min(20 + static_cast<int>(rng() % 40), width);
      const auto boost = [](int c) { return static_cast<uint8_t>(std::clamp((3 * c - 128) >> 1, 0, 255)); };
      for (int p = 1; p < 3; ++p) {
        for (int row = 0; row < height; ++row) {
          uint8_t* __restrict line = planes[p] + static_cast<size_t>(row) * row_bytes;
          std::copy(line, line + width, scratch);
          const uint8_t edge = boost(scratch[0]);
          std::fill(line, line + shift, edge);
          for (int col = shift; col < width; ++col) line[col] = boost(scratch[col - shift]);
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
        RotateRight(plane, static_cast<size_t>(height) * row_bytes, static_cast<size_t>(roll % height) * row_bytes,
                    scratch);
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
