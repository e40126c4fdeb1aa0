#include "render_scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "omniform/target_clones.h"

namespace omniform::sim::render {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Slack of the ray domain of a surface: the domain only skips pixels, the
// exact test decides, so a generous margin costs a few tests and no bytes.
constexpr double kAzimuthMargin = 1e-4;  // [rad]
constexpr double kTanMargin = 1e-4;      // relative

uint8_t ClampByte(double value) { return static_cast<uint8_t>(std::clamp(value, 0.0, 255.0)); }

// Shading of a side face: lighter when it faces the light (world +x, +y);
// `facing` is the world normal's x + y.
Yuv ShadeSide(const Yuv& base, double facing) {
  const double lambert = 0.5 * (1.0 + 0.7071 * facing);
  return {ClampByte(base.y * (0.6 + 0.6 * lambert)), base.u, base.v};
}

double WrapAngle(double angle) { return std::remainder(angle, 2.0 * kPi); }

double SegmentDistance(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp(-a.dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (a + t * ab).norm();
}

// tan(elevation) of the points at heights [z0, z1] and horizontal distances
// [near, far] from the viewpoint at height h.
void TanRange(double z0, double z1, double h, double near, double far, Surface* s) {
  if (!(near > 1e-9)) {
    s->tan_low = -kInfinity;
    s->tan_high = kInfinity;
    return;
  }
  double low = kInfinity, high = -kInfinity;
  for (double z : {z0, z1}) {
    for (double rho : {near, far}) {
      low = std::min(low, (z - h) / rho);
      high = std::max(high, (z - h) / rho);
    }
  }
  s->tan_low = low - kTanMargin * (1.0 + std::abs(low));
  s->tan_high = high + kTanMargin * (1.0 + std::abs(high));
}

}  // namespace

Eigen::Vector3f StoredRay(const Eigen::Vector3d& lifted) {
  return {static_cast<float>(lifted.x()), static_cast<float>(lifted.y()), static_cast<float>(lifted.z())};
}

std::vector<Eigen::Vector2d> BoxPolygon(double cx, double cy, double theta, double length, double width) {
  const double c = std::cos(theta), s = std::sin(theta);
  std::vector<Eigen::Vector2d> corners;
  for (const auto& [u, v] : {std::pair{0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}, {-0.5, -0.5}}) {
    const double x = u * length, y = v * width;
    corners.emplace_back(cx + c * x - s * y, cy + s * x + c * y);
  }
  return corners;
}

Surface SeenFrom(const WorldSurface& world, double eye_x, double eye_y, double eye_height, double theta) {
  const double c = std::cos(theta), sn = std::sin(theta);
  auto to_body = [&](const Eigen::Vector2d& p) {
    const double dx = p.x() - eye_x, dy = p.y() - eye_y;
    return Eigen::Vector2d(c * dx + sn * dy, -sn * dx + c * dy);
  };
  Surface s;
  s.cylinder = world.cylinder;
  s.z0 = world.z0;
  s.z1 = world.z1;
  s.cap = world.cap;
  s.side = world.side;
  s.top = world.top;
  s.light = Eigen::Vector2d(c + sn, c - sn);  // Rᵀ (1, 1)
  if (s.cylinder) {
    s.centre = to_body(world.centre);
    s.radius = world.radius;
    const double distance = s.centre.norm();
    s.visible = distance > s.radius;  // inside it: Intersect meets nothing
    s.nearest = std::max(0.0, distance - s.radius);
    if (!s.visible) return s;
    const double half = std::asin(std::min(1.0, s.radius / distance));
    const double azimuth = std::atan2(s.centre.y(), s.centre.x());
    s.azimuth_low = azimuth - half - kAzimuthMargin;
    s.azimuth_high = azimuth + half + kAzimuthMargin;
    TanRange(s.z0, s.z1, eye_height, distance - s.radius, distance + s.radius, &s);
    return s;
  }
  const size_t n = std::min(world.polygon.size(), static_cast<size_t>(Surface::kMaxVertices));
  s.vertices = static_cast<int>(n);
  for (size_t i = 0; i < n; ++i) s.vertex[i] = to_body(world.polygon[i]);
  bool inside = true;
  double near = kInfinity, far = 0.0;
  Eigen::Vector2d mean(0, 0);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d& a = s.vertex[i];
    const Eigen::Vector2d& b = s.vertex[(i + 1) % n];
    s.normal[i] = Eigen::Vector2d(b.y() - a.y(), a.x() - b.x());
    s.numerator[i] = s.normal[i].dot(a);
    inside = inside && s.numerator[i] >= 0.0;
    const Eigen::Vector2d& wa = world.polygon[i];
    const Eigen::Vector2d& wb = world.polygon[(i + 1) % n];
    const Eigen::Vector2d world_normal = Eigen::Vector2d(wb.y() - wa.y(), wa.x() - wb.x()).normalized();
    s.edge_colour[i] = ShadeSide(s.side, world_normal.x() + world_normal.y());
    near = std::min(near, SegmentDistance(a, b));
    far = std::max(far, a.norm());
    mean += a;
  }
  s.nearest = inside ? 0.0 : near;
  if (inside || n < 3) {
    s.everywhere = true;
    s.tan_low = -kInfinity;
    s.tan_high = kInfinity;
    return s;
  }
  // A convex footprint that does not hold the viewpoint spans less than π.
  const double reference = std::atan2(mean.y(), mean.x());
  double low = 0.0, high = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double delta = WrapAngle(std::atan2(s.vertex[i].y(), s.vertex[i].x()) - reference);
    low = std::min(low, delta);
    high = std::max(high, delta);
  }
  s.azimuth_low = reference + low - kAzimuthMargin;
  s.azimuth_high = reference + high + kAzimuthMargin;
  TanRange(s.z0, s.z1, eye_height, near, far, &s);
  return s;
}

Hit Intersect(const Eigen::Vector3d& d, double eye_height, const Surface& s) {
  Hit hit;
  const double h = eye_height;
  if (s.cylinder) {
    const double ocx = -s.centre.x(), ocy = -s.centre.y();
    const double a = d.x() * d.x() + d.y() * d.y();
    const double c = ocx * ocx + ocy * ocy - s.radius * s.radius;
    if (c <= 0.0) return hit;  // inside the cylinder
    if (a > 1e-18) {
      const double b = 2.0 * (d.x() * ocx + d.y() * ocy);
      const double discriminant = b * b - 4.0 * a * c;
      if (discriminant >= 0.0) {
        const double t = (-b - std::sqrt(discriminant)) / (2.0 * a);
        const double z = h + t * d.z();
        if (t > 0.0 && z >= s.z0 && z <= s.z1) {
          const double nx = (ocx + t * d.x()) / s.radius, ny = (ocy + t * d.y()) / s.radius;
          hit.t = t;
          hit.colour = ShadeSide(s.side, s.light.x() * nx + s.light.y() * ny);
          return hit;
        }
      }
    }
    if (s.cap && d.z() < 0.0 && h > s.z1) {
      const double t = (s.z1 - h) / d.z();
      const double px = ocx + t * d.x(), py = ocy + t * d.y();
      if (px * px + py * py <= s.radius * s.radius) {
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
  for (int i = 0; i < s.vertices; ++i) {
    const double denominator = s.normal[i].x() * d.x() + s.normal[i].y() * d.y();
    if (std::abs(denominator) < 1e-18) {
      if (s.numerator[i] < 0.0) return hit;  // parallel and outside
      continue;
    }
    const double t = s.numerator[i] / denominator;
    if (denominator < 0.0) {
      if (t > t_in) {
        t_in = t;
        entered = i;
      }
    } else {
      t_out = std::min(t_out, t);
    }
  }
  if (t_in < 0.0 || entered < 0) return hit;  // behind, or the eye is inside
  double tz_in = -kInfinity, tz_out = kInfinity;
  if (std::abs(d.z()) < 1e-18) {
    if (h < s.z0 || h > s.z1) return hit;
  } else {
    const double ta = (s.z0 - h) / d.z(), tb = (s.z1 - h) / d.z();
    tz_in = std::min(ta, tb);
    tz_out = std::max(ta, tb);
  }
  const double t = std::max(t_in, tz_in);
  if (t <= 0.0 || t > std::min(t_out, tz_out)) return hit;
  hit.t = t;
  if (tz_in > t_in) {
    hit.colour = d.z() < 0 ? s.top : s.side;  // entered through the top (or, looking up, the bottom)
  } else {
    hit.colour = s.edge_colour[entered];
  }
  return hit;
}


// Four doubles and their lane masks (GCC vector extensions: SSE2 pairs by
// default, one AVX register in the AVX2 and x86-64-v4 clones). Every lane
// runs Intersect's prism arithmetic, the same IEEE operations in the same
// order (no FMA: the file is built with -ffp-contract=off), its branches
// turned into lane selects, so that the depths are Intersect's to the bit.
typedef double RayLanes __attribute__((vector_size(32)));
typedef int64_t LaneMask __attribute__((vector_size(32)));
typedef float FloatLanes __attribute__((vector_size(16)));
static_assert(sizeof(RayLanes) / sizeof(double) == kRayLanes, "one lane per ray");

OMNIFORM_TARGET_CLONES("arch=x86-64-v4", "avx2", "default")
void IntersectPrism(const float* x, const float* y, const float* z, int n, double eye_height, const Surface& s,
                    double* t, int8_t* face) {
  const double h = eye_height;
  const double below = s.z0 - h, above = s.z1 - h;
  const bool level_misses = h < s.z0 || h > s.z1;  // a level ray misses the slab
  const RayLanes infinity = RayLanes{} + kInfinity;
  for (int k = 0; k < n; k += kRayLanes) {
    FloatLanes fx, fy, fz;
    std::memcpy(&fx, x + k, sizeof fx);
    std::memcpy(&fy, y + k, sizeof fy);
    std::memcpy(&fz, z + k, sizeof fz);
    const RayLanes dx = __builtin_convertvector(fx, RayLanes);
    const RayLanes dy = __builtin_convertvector(fy, RayLanes);
    const RayLanes dz = __builtin_convertvector(fz, RayLanes);
    // Cyrus–Beck against each side's half-plane.
    RayLanes t_in = -infinity, t_out = infinity;
    LaneMask entered = LaneMask{} - 1;
    LaneMask none = LaneMask{};
    for (int i = 0; i < s.vertices; ++i) {
      const RayLanes denominator = s.normal[i].x() * dx + s.normal[i].y() * dy;
      const LaneMask parallel = (denominator < 1e-18) & (denominator > -1e-18);
      if (s.numerator[i] < 0.0) none |= parallel;  // parallel and outside
      const RayLanes ti = s.numerator[i] / denominator;
      const LaneMask entering = ~parallel & (denominator < 0.0);
      const LaneMask later = entering & (ti > t_in);
      t_in = later ? ti : t_in;
      entered = later ? LaneMask{} + i : entered;
      const LaneMask leaving = ~parallel & ~(denominator < 0.0);
      t_out = (leaving & (ti < t_out)) ? ti : t_out;  // std::min(t_out, ti)
    }
    none |= (t_in < 0.0) | (entered < 0);  // behind, or the eye is inside
    // The slab z0 <= z <= z1.
    const LaneMask level = (dz < 1e-18) & (dz > -1e-18);
    if (level_misses) none |= level;
    const RayLanes ta = below / dz, tb = above / dz;
    const RayLanes tz_in = level ? -infinity : ((tb < ta) ? tb : ta);   // std::min(ta, tb)
    const RayLanes tz_out = level ? infinity : ((ta < tb) ? tb : ta);   // std::max(ta, tb)
    const RayLanes hit = (t_in < tz_in) ? tz_in : t_in;                  // std::max(t_in, tz_in)
    const RayLanes limit = (tz_out < t_out) ? tz_out : t_out;           // std::min(t_out, tz_out)
    none |= (hit <= 0.0) | (hit > limit);
    const RayLanes depth = none ? infinity : hit;
    const LaneMask slab_face = (dz < 0.0) ? LaneMask{} + kTopFace : LaneMask{} + kBottomFace;
    const LaneMask hit_face = none ? LaneMask{} + kNoFace : ((tz_in > t_in) ? slab_face : entered);
    std::memcpy(t + k, &depth, sizeof depth);
    for (int lane = 0; lane < kRayLanes; ++lane) face[k + lane] = static_cast<int8_t>(hit_face[lane]);
  }
}

}  // namespace omniform::sim::render
