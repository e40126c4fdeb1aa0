#include "omniform/sim/omni_renderer.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "omniform/vision/catadioptric_camera.h"

namespace omniform::sim {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kTile = 0.5;      // [m] floor tiles
constexpr double kGrout = 0.015;   // [m] dark line between tiles
constexpr uint8_t kBlack = 16;     // video black (Y of BT.601)

struct Yuv {
  uint8_t y, u, v;
};

uint8_t ClampByte(double value) { return static_cast<uint8_t>(std::clamp(value, 0.0, 255.0)); }

// Every random draw of a frame comes from (seed, robot, tick): the same
// frame whatever order the robots are drawn in.
uint64_t FrameSeed(int seed, int robot, int64_t tick) {
  uint64_t h = 0x9E3779B97F4A7C15ULL * (static_cast<uint64_t>(seed) + 1);
  h ^= static_cast<uint64_t>(robot) * 0xBF58476D1CE4E5B9ULL;
  h ^= static_cast<uint64_t>(tick) * 0x94D049BB133111EBULL;
  return h ^ (h >> 31);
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

// One vertical surface of the scene: a convex prism or a cylinder, z in [z0, z1].
struct Surface {
  bool cylinder = false;
  std::vector<Eigen::Vector2d> polygon;  // counter-clockwise, prism
  Eigen::Vector2d centre{0, 0};          // cylinder
  double radius = 0.0;
  double z0 = 0.0, z1 = 0.0;
  bool cap = true;  // draw the top face
  Yuv side{128, 128, 128}, top{128, 128, 128};
  cv::Rect box;  // pixels it may cover
};

struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;  // unit
};

struct Hit {
  double t = kInfinity;
  Yuv colour{kBlack, 128, 128};
};

// Shading of a side face: lighter when it faces the light (from +x, +y).
Yuv ShadeSide(const Yuv& base, double normal_x, double normal_y) {
  const double lambert = 0.5 * (1.0 + 0.7071 * (normal_x + normal_y));
  return {ClampByte(base.y * (0.6 + 0.6 * lambert)), base.u, base.v};
}

Hit Intersect(const Ray& ray, const Surface& s) {
  Hit hit;
  const Eigen::Vector3d& o = ray.origin;
  const Eigen::Vector3d& d = ray.direction;
  if (s.cylinder) {
    const Eigen::Vector2d oc(o.x() - s.centre.x(), o.y() - s.centre.y());
    const double a = d.x() * d.x() + d.y() * d.y();
    const double c = oc.squaredNorm() - s.radius * s.radius;
    if (c <= 0.0) return hit;  // inside the cylinder: its own body, masked elsewhere
    if (a > 1e-18) {
      const double b = 2.0 * (d.x() * oc.x() + d.y() * oc.y());
      const double discriminant = b * b - 4.0 * a * c;
      if (discriminant >= 0.0) {
        const double t = (-b - std::sqrt(discriminant)) / (2.0 * a);
        const double z = o.z() + t * d.z();
        if (t > 0.0 && z >= s.z0 && z <= s.z1) {
          const Eigen::Vector2d n = (oc + t * Eigen::Vector2d(d.x(), d.y())) / s.radius;
          hit.t = t;
          hit.colour = ShadeSide(s.side, n.x(), n.y());
          return hit;
        }
      }
    }
    if (s.cap && d.z() < 0.0 && o.z() > s.z1) {
      const double t = (s.z1 - o.z()) / d.z();
      const Eigen::Vector2d p(oc.x() + t * d.x(), oc.y() + t * d.y());
      if (p.squaredNorm() <= s.radius * s.radius) {
        hit.t = t;
        hit.colour = s.top;
      }
    }
    return hit;
  }
  // Convex prism: clip the ray against each side's half-plane (Cyrus–Beck),
  // then against the slab z0 <= z <= z1.
  double t_in = -kInfinity, t_out = kInfinity;
  int entered = -1;
  const size_t n = s.polygon.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = s.polygon[i];
    const Eigen::Vector2d& b = s.polygon[(i + 1) % n];
    const Eigen::Vector2d normal(b.y() - a.y(), a.x() - b.x());  // outward for counter-clockwise
    const double numerator = normal.x() * (a.x() - o.x()) + normal.y() * (a.y() - o.y());
    const double denominator = normal.x() * d.x() + normal.y() * d.y();
    if (std::abs(denominator) < 1e-18) {
      if (numerator < 0.0) return hit;  // parallel and outside
      continue;
    }
    const double t = numerator / denominator;
    if (denominator < 0.0) {
      if (t > t_in) {
        t_in = t;
        entered = static_cast<int>(i);
      }
    } else {
      t_out = std::min(t_out, t);
    }
  }
  if (t_in < 0.0 || entered < 0) return hit;  // behind, or the eye is inside
  double tz_in = -kInfinity, tz_out = kInfinity;
  if (std::abs(d.z()) < 1e-18) {
    if (o.z() < s.z0 || o.z() > s.z1) return hit;
  } else {
    const double ta = (s.z0 - o.z()) / d.z(), tb = (s.z1 - o.z()) / d.z();
    tz_in = std::min(ta, tb);
    tz_out = std::max(ta, tb);
  }
  const double t = std::max(t_in, tz_in);
  if (t <= 0.0 || t > std::min(t_out, tz_out)) return hit;
  hit.t = t;
  if (tz_in > t_in) {
    hit.colour = d.z() < 0 ? s.top : s.side;  // entered through the top (or, looking up, the bottom)
  } else {
    const Eigen::Vector2d& a = s.polygon[static_cast<size_t>(entered)];
    const Eigen::Vector2d& b = s.polygon[(static_cast<size_t>(entered) + 1) % n];
    const Eigen::Vector2d normal = Eigen::Vector2d(b.y() - a.y(), a.x() - b.x()).normalized();
    hit.colour = ShadeSide(s.side, normal.x(), normal.y());
  }
  return hit;
}

Yuv FloorColour(double x, double y) {
  // floor() by an offset truncation: the floor is far smaller than 1e6 tiles,
  // and a libm call per pixel is most of the floor's cost.
  constexpr double kOffset = 1 << 20;
  const double qx = x * (1.0 / kTile) + kOffset, qy = y * (1.0 / kTile) + kOffset;
  const auto ix = static_cast<int64_t>(qx), iy = static_cast<int64_t>(qy);
  const double fx = qx - static_cast<double>(ix), fy = qy - static_cast<double>(iy);
  if (fx < kGrout / kTile || fy < kGrout / kTile) return {70, 128, 128};
  return ((ix + iy) & 1) ? Yuv{150, 124, 132} : Yuv{120, 130, 126};
}

const Yuv kFar{105, 128, 128};     // the floor beyond kMaxRange
const Yuv kAbove{190, 134, 120};   // walls of the room above the horizon

struct OmniRenderer::Camera {
  explicit Camera(const config::RobotConfig& robot) : model(robot.camera), params(robot.camera), self(robot) {}
  vision::CatadioptricCamera model;
  config::CameraParams params;
  config::RobotConfig self;
  std::vector<int> pixels;               // indices of pixels inside the image circle, not own body
  std::vector<Eigen::Vector3f> rays;     // body-frame unit rays, one per pixel index
  std::vector<uint8_t> kind;             // 0 outside the mirror, 1 scene, 2 own body
  // Per entry of `pixels`: where its ray meets the floor (body frame) and at
  // what distance along the ray; depth < 0: above the horizon, or the floor
  // is beyond kMaxRange (`far`).
  std::vector<Eigen::Vector2d> floor_point;
  std::vector<float> floor_depth;
  std::vector<uint8_t> far;
  mutable std::vector<float> depth;      // the z-buffer, reused frame to frame
};

struct OmniRenderer::Scene {
  Eigen::Vector3d eye{0, 0, 0};  // world
  double cos_theta = 1.0, sin_theta = 0.0, theta = 0.0;
  std::vector<Surface> surfaces;
};

namespace {

std::vector<Eigen::Vector2d> BoxPolygon(double cx, double cy, double theta, double length, double width) {
  const double c = std::cos(theta), s = std::sin(theta);
  std::vector<Eigen::Vector2d> corners;
  for (const auto& [u, v] : {std::pair{0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}, {-0.5, -0.5}}) {
    const double x = u * length, y = v * width;
    corners.emplace_back(cx + c * x - s * y, cy + s * x + c * y);
  }
  return corners;  // counter-clockwise
}

// Where a body-frame ray (as stored: float) meets the floor. The fast path
// and the reference both use exactly this, so that they agree to the bit.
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

Ray WorldRay(const Eigen::Vector3d& eye, double cos_theta, double sin_theta, const Eigen::Vector3f& body) {
  const double bx = body.x(), by = body.y(), bz = body.z();
  return {eye, Eigen::Vector3d(cos_theta * bx - sin_theta * by, sin_theta * bx + cos_theta * by, bz)};
}

}  // namespace

OmniRenderer::OmniRenderer(const config::ScenarioConfig& scenario, RendererOptions options)
    : scenario_(scenario), options_(options) {
  for (const config::RobotConfig& robot : scenario.robots) {
    auto camera = std::make_unique<Camera>(robot);
    const int width = robot.camera.width, height = robot.camera.height;
    camera->rays.assign(static_cast<size_t>(width) * static_cast<size_t>(height), Eigen::Vector3f::Zero());
    camera->kind.assign(camera->rays.size(), 0);
    for (int v = 0; v < height; ++v) {
      for (int u = 0; u < width; ++u) {
        const auto ray = camera->model.Lift(Eigen::Vector2d(u, v));
        // Beyond the mirror's rim: no image.
        if (!ray || std::asin(std::clamp(ray->z(), -1.0, 1.0)) > robot.camera.max_elevation) continue;
        const size_t index = static_cast<size_t>(v) * static_cast<size_t>(width) + static_cast<size_t>(u);
        camera->rays[index] = ray->cast<float>();
        const bool own = SeesOwnBody(*ray, robot);
        camera->kind[index] = own ? 2 : 1;
        if (own) continue;
        camera->pixels.push_back(static_cast<int>(index));
        const FloorPoint floor = FloorOf(camera->rays[index], robot.camera.mount_height);
        camera->floor_point.push_back(floor.body);
        camera->floor_depth.push_back(floor.near ? static_cast<float>(floor.t) : -1.0f);
        camera->far.push_back(floor.far);
      }
    }
    camera->depth.assign(camera->rays.size(), 0.0f);
    cameras_.push_back(std::move(camera));
  }
  // A tile of Gaussian noise, wider than a frame's row, reused at a random
  // offset each frame: fast, and still uncorrelated from pixel to pixel.
  std::mt19937_64 rng(FrameSeed(scenario.run.seed, 0, -1));
  std::normal_distribution<double> gauss(0.0, scenario.sensing.pixel_noise);
  noise_.resize(1 << 20);
  for (int8_t& n : noise_) n = static_cast<int8_t>(std::clamp(std::lround(gauss(rng)), -127L, 127L));
}

OmniRenderer::~OmniRenderer() = default;

OmniRenderer::Scene OmniRenderer::BuildScene(int robot, const SimWorld& world) const {
  Scene scene;
  const TruckState self = world.Truck(robot);
  const config::RobotConfig& me = scenario_.robots.at(static_cast<size_t>(robot - 1));
  scene.eye = Eigen::Vector3d(self.pose.x, self.pose.y, me.camera.mount_height);
  scene.theta = self.pose.theta;
  scene.cos_theta = std::cos(self.pose.theta);
  scene.sin_theta = std::sin(self.pose.theta);
  for (const config::ObstacleConfig& o : scenario_.obstacles) {
    Surface s;
    s.z1 = o.height;
    s.side = {95, 120, 136};
    s.top = {175, 124, 132};
    switch (o.type) {
      case config::ObstacleType::kBox: s.polygon = BoxPolygon(o.x, o.y, o.theta, o.length, o.width); break;
      case config::ObstacleType::kPolygon:
        for (const auto& v : o.vertices) s.polygon.emplace_back(v[0], v[1]);
        break;
      case config::ObstacleType::kDisc:
        s.cylinder = true;
        s.centre = {o.x, o.y};
        s.radius = o.radius;
        break;
      case config::ObstacleType::kWall: {
        const double dx = o.to[0] - o.from[0], dy = o.to[1] - o.from[1];
        s.polygon = BoxPolygon((o.from[0] + o.to[0]) / 2, (o.from[1] + o.to[1]) / 2, std::atan2(dy, dx),
                               std::hypot(dx, dy), o.thickness);
        break;
      }
    }
    scene.surfaces.push_back(std::move(s));
  }
  for (int i = 0; i < world.object_count(); ++i) {
    const config::ObjectConfig& o = scenario_.objects[static_cast<size_t>(i)];
    const ObjectState state = world.Object(i);
    Surface s;
    s.polygon = BoxPolygon(state.pose.x, state.pose.y, state.pose.theta, o.length, o.width);
    s.z1 = o.height;
    s.side = {120, 110, 150};
    s.top = {150, 108, 152};
    scene.surfaces.push_back(std::move(s));
  }
  for (int r = 1; r <= world.robot_count(); ++r) {
    if (r == robot) continue;
    const config::RobotConfig& other = scenario_.robots[static_cast<size_t>(r - 1)];
    const TruckState truck = world.Truck(r);
    Surface chassis;
    chassis.polygon = BoxPolygon(truck.pose.x, truck.pose.y, truck.pose.theta, other.truck.length, other.truck.width);
    chassis.z1 = kChassisHeight;
    chassis.side = {45, 128, 128};
    chassis.top = {55, 128, 128};
    scene.surfaces.push_back(std::move(chassis));
    Surface collar;
    collar.cylinder = true;
    collar.centre = {truck.pose.x, truck.pose.y};
    collar.radius = other.collar.radius;
    collar.z0 = other.collar.height - other.collar.band_height / 2;
    collar.z1 = other.collar.height + other.collar.band_height / 2;
    collar.cap = false;
    Yuv colour{128, 128, 128};
    for (const config::ColorConfig& c : scenario_.colors) {
      if (c.name == other.color) colour = {ClampByte(c.yuv[0]), ClampByte(c.yuv[1]), ClampByte(c.yuv[2])};
    }
    collar.side = colour;
    collar.top = colour;
    scene.surfaces.push_back(std::move(collar));
  }
  // Each surface's pixels: the bounding box of its projected outline,
  // sampled densely (straight edges project to curves) and widened.
  const Camera& camera = *cameras_.at(static_cast<size_t>(robot - 1));
  const cv::Rect image(0, 0, camera.params.width, camera.params.height);
  auto to_body = [&](double x, double y, double z) {
    const double dx = x - scene.eye.x(), dy = y - scene.eye.y();
    return Eigen::Vector3d(scene.cos_theta * dx + scene.sin_theta * dy, -scene.sin_theta * dx + scene.cos_theta * dy,
                           z - scene.eye.z());
  };
  std::vector<Surface> kept;
  for (Surface& s : scene.surfaces) {
    std::vector<Eigen::Vector2d> outline;
    if (s.cylinder) {
      for (int k = 0; k < 32; ++k) {
        const double a = 2.0 * 3.14159265358979323846 * k / 32;
        outline.emplace_back(s.centre.x() + s.radius * std::cos(a), s.centre.y() + s.radius * std::sin(a));
      }
    } else {
      for (size_t i = 0; i < s.polygon.size(); ++i) {
        const Eigen::Vector2d& a = s.polygon[i];
        const Eigen::Vector2d& b = s.polygon[(i + 1) % s.polygon.size()];
        for (int k = 0; k < 12; ++k) outline.push_back(a + (b - a) * (k / 12.0));
      }
    }
    double nearest = kInfinity;
    for (const auto& p : outline) nearest = std::min(nearest, std::hypot(p.x() - scene.eye.x(), p.y() - scene.eye.y()));
    if (nearest > kMaxRange) continue;
    double u0 = kInfinity, v0 = kInfinity, u1 = -kInfinity, v1 = -kInfinity;
    bool everywhere = false;
    for (const auto& p : outline) {
      for (double z : {s.z0, s.z1, 0.5 * (s.z0 + s.z1)}) {
        const auto pixel = camera.model.Project(to_body(p.x(), p.y(), z));
        if (!pixel) {
          everywhere = true;
          continue;
        }
        u0 = std::min(u0, pixel->x());
        v0 = std::min(v0, pixel->y());
        u1 = std::max(u1, pixel->x());
        v1 = std::max(v1, pixel->y());
      }
    }
    // A surface around the image centre (the viewpoint above it or very
    // near) wraps round: the whole image.
    if (everywhere || u1 - u0 > 0.9 * image.width) {
      s.box = image;
    } else {
      constexpr int kMargin = 3;
      s.box = cv::Rect(cv::Point(static_cast<int>(std::floor(u0)) - kMargin, static_cast<int>(std::floor(v0)) - kMargin),
                       cv::Point(static_cast<int>(std::ceil(u1)) + kMargin + 1, static_cast<int>(std::ceil(v1)) + kMargin + 1)) &
              image;
    }
    kept.push_back(std::move(s));
  }
  scene.surfaces = std::move(kept);
  return scene;
}

void OmniRenderer::Shade(const Camera& camera, const Scene& scene, cv::Mat* yuv) const {
  const int width = camera.params.width;
  yuv->create(camera.params.height, width, CV_8UC3);
  yuv->setTo(cv::Scalar(kBlack, 128, 128));
  std::vector<float>& depth = camera.depth;
  std::fill(depth.begin(), depth.end(), std::numeric_limits<float>::infinity());
  auto* out = yuv->ptr<cv::Vec3b>(0);
  const double cos_t = scene.cos_theta, sin_t = scene.sin_theta, ex = scene.eye.x(), ey = scene.eye.y();
  for (size_t k = 0; k < camera.pixels.size(); ++k) {
    const auto index = static_cast<size_t>(camera.pixels[k]);
    Yuv colour = camera.far[k] ? kFar : kAbove;
    const float t = camera.floor_depth[k];
    if (t > 0.0f) {
      const double bx = camera.floor_point[k].x(), by = camera.floor_point[k].y();
      colour = FloorColour(ex + cos_t * bx - sin_t * by, ey + sin_t * bx + cos_t * by);
      depth[index] = t;
    }
    out[index] = cv::Vec3b(colour.y, colour.u, colour.v);
  }
  for (const Surface& s : scene.surfaces) {
    for (int v = s.box.y; v < s.box.y + s.box.height; ++v) {
      for (int u = s.box.x; u < s.box.x + s.box.width; ++u) {
        const size_t index = static_cast<size_t>(v) * static_cast<size_t>(width) + static_cast<size_t>(u);
        if (camera.kind[index] != 1) continue;
        const Hit hit = Intersect(WorldRay(scene.eye, scene.cos_theta, scene.sin_theta, camera.rays[index]), s);
        if (hit.t < static_cast<double>(depth[index])) {
          depth[index] = static_cast<float>(hit.t);
          out[index] = cv::Vec3b(hit.colour.y, hit.colour.u, hit.colour.v);
        }
      }
    }
  }
}

void OmniRenderer::ShadeExhaustive(const Camera& camera, const Scene& scene, cv::Mat* yuv) const {
  // The reference a per-pixel ray caster computes: lift every pixel, test
  // the floor and every surface, keep the nearest. No tables, no culling.
  const int width = camera.params.width, height = camera.params.height;
  yuv->create(height, width, CV_8UC3);
  yuv->setTo(cv::Scalar(kBlack, 128, 128));
  for (int v = 0; v < height; ++v) {
    auto* row = yuv->ptr<cv::Vec3b>(v);
    for (int u = 0; u < width; ++u) {
      const size_t index = static_cast<size_t>(v) * static_cast<size_t>(width) + static_cast<size_t>(u);
      if (camera.kind[index] != 1) continue;  // outside the mirror or own body
      const auto lifted = camera.model.Lift(Eigen::Vector2d(u, v));
      if (!lifted) continue;
      const Eigen::Vector3f body = lifted->cast<float>();
      const Ray ray = WorldRay(scene.eye, scene.cos_theta, scene.sin_theta, body);
      double best = kInfinity;
      Yuv colour = kAbove;
      const FloorPoint floor = FloorOf(body, scene.eye.z());
      if (floor.near) {
        const double bx = floor.body.x(), by = floor.body.y();
        colour = FloorColour(scene.eye.x() + scene.cos_theta * bx - scene.sin_theta * by,
                             scene.eye.y() + scene.sin_theta * bx + scene.cos_theta * by);
        best = static_cast<double>(static_cast<float>(floor.t));  // the fast path's z-buffer is float
      } else if (floor.far) {
        colour = kFar;
      }
      for (const Surface& s : scene.surfaces) {
        const Hit hit = Intersect(ray, s);
        if (hit.t < best) {
          best = hit.t;
          colour = hit.colour;
        }
      }
      row[u] = cv::Vec3b(colour.y, colour.u, colour.v);
    }
  }
}

void OmniRenderer::RenderYuv(int robot, const SimWorld& world, cv::Mat* yuv) {
  const Camera& camera = *cameras_.at(static_cast<size_t>(robot - 1));
  const Scene scene = BuildScene(robot, world);
  if (options_.exhaustive) {
    ShadeExhaustive(camera, scene, yuv);
  } else {
    Shade(camera, scene, yuv);
  }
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

RenderResult OmniRenderer::Render(int robot, const SimWorld& world, int64_t tick, omniform_msgs::frame_t* frame) {
  const Camera& camera = *cameras_.at(static_cast<size_t>(robot - 1));
  const int width = camera.params.width, height = camera.params.height;
  RenderResult result;
  result.corruption = CorruptionOf(robot, tick);
  cv::Mat yuv;
  if (!result.dropped()) RenderYuv(robot, world, &yuv);
  std::mt19937_64 rng(FrameSeed(scenario_.run.seed, robot, tick));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  if (!options_.clean && !result.dropped()) {
    // Brightness of this frame, then sensor noise, on Y (everywhere, as a
    // sensor's: the black outside the mirror is noisy too). Fixed point.
    const double gain = 1.0 + scenario_.sensing.brightness_variation * (2.0 * unit(rng) - 1.0);
    const int gain_256 = static_cast<int>(std::lround(256.0 * gain));
    const size_t pixels = static_cast<size_t>(width) * static_cast<size_t>(height);
    const size_t span = noise_.size() > pixels ? noise_.size() - pixels : 1;
    const int8_t* noise = noise_.data() + static_cast<size_t>(rng() % span);
    auto* p = yuv.ptr<uint8_t>(0);
    for (size_t i = 0; i < pixels && i < noise_.size(); ++i) {
      const int y = ((p[3 * i] * gain_256) >> 8) + noise[i];
      p[3 * i] = static_cast<uint8_t>(y < 0 ? 0 : (y > 255 ? 255 : y));
    }
    {
      switch (result.corruption) {
        case Corruption::kTearing: {
          const int from = height / 4 + static_cast<int>(rng() % static_cast<uint64_t>(height / 2));
          const int shift = 20 + static_cast<int>(rng() % 80);
          for (int v = from; v < height; ++v) {
            cv::Mat row = yuv.row(v).clone();
            for (int u = 0; u < width; ++u) yuv.at<cv::Vec3b>(v, u) = row.at<cv::Vec3b>(0, (u + width - shift) % width);
          }
          break;
        }
        case Corruption::kSnow: {
          const double density = 0.05 + 0.10 * unit(rng);
          for (int v = 0; v < height; ++v) {
            for (int u = 0; u < width; ++u) {
              if (unit(rng) < density) yuv.at<cv::Vec3b>(v, u) = cv::Vec3b(ClampByte(180 + 75 * unit(rng)), 128, 128);
            }
          }
          break;
        }
        case Corruption::kColorBleeding: {
          const int shift = 20 + static_cast<int>(rng() % 40);
          cv::Mat original = yuv.clone();
          for (int v = 0; v < height; ++v) {
            for (int u = 0; u < width; ++u) {
              const cv::Vec3b& from = original.at<cv::Vec3b>(v, std::max(0, u - shift));
              cv::Vec3b& to = yuv.at<cv::Vec3b>(v, u);
              to[1] = ClampByte(1.5 * (from[1] - 128) + 128);
              to[2] = ClampByte(1.5 * (from[2] - 128) + 128);
            }
          }
          break;
        }
        case Corruption::kLostSync: {
          const int roll = 40 + static_cast<int>(rng() % static_cast<uint64_t>(height / 2));
          cv::Mat original = yuv.clone();
          for (int v = 0; v < height; ++v) original.row(v).copyTo(yuv.row((v + roll) % height));
          yuv.rowRange(roll - std::min(roll, 12), roll).setTo(cv::Scalar(kBlack, 128, 128));
          break;
        }
        default: break;
      }
    }
  }
  frame->width = width;
  frame->height = height;
  frame->camera_id = 0;
  if (result.dropped()) {
    frame->size = 0;
    frame->data.clear();
    frame->format = options_.bgr ? omniform_msgs::frame_t::FORMAT_BGR : omniform_msgs::frame_t::FORMAT_YUYV;
    return result;
  }
  // Pack 4:2:2 as a frame grabber delivers it: a pair of pixels shares the
  // mean chroma. Straight into the message, unless BGR is wanted.
  cv::Mat yuyv;
  if (options_.bgr) {
    yuyv.create(height, width, CV_8UC2);
  } else {
    frame->data.resize(static_cast<size_t>(width) * static_cast<size_t>(height) * 2);
    yuyv = cv::Mat(height, width, CV_8UC2, frame->data.data());
  }
  for (int v = 0; v < height; ++v) {
    const auto* in = yuv.ptr<cv::Vec3b>(v);
    auto* out = yuyv.ptr<uint8_t>(v);
    for (int u = 0; u + 1 < width; u += 2) {
      out[2 * u + 0] = in[u][0];
      out[2 * u + 1] = static_cast<uint8_t>((in[u][1] + in[u + 1][1] + 1) / 2);
      out[2 * u + 2] = in[u + 1][0];
      out[2 * u + 3] = static_cast<uint8_t>((in[u][2] + in[u + 1][2] + 1) / 2);
    }
  }
  if (options_.bgr) {
    cv::Mat bgr;
    cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
    frame->data.assign(bgr.data, bgr.data + bgr.total() * bgr.elemSize());
    frame->format = omniform_msgs::frame_t::FORMAT_BGR;
  } else {
    frame->format = omniform_msgs::frame_t::FORMAT_YUYV;
  }
  frame->size = static_cast<int32_t>(frame->data.size());
  return result;
}

}  // namespace omniform::sim
