#pragma once
// The geometry OmniRenderer draws, in one robot's body frame (private to
// src/sim): the floor's texture and the vertical surfaces (prisms and
// cylinders) with the exact ray test both the fast renderer and the
// per-pixel reference use — one function each, so that the two agree to the
// byte. Body frame: x forward, y left, z up from the floor; the viewpoint
// is at (0, 0, h), h the camera's mount height. Metres, radians.

#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

namespace omniform::sim::render {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr uint8_t kBlack = 16;  // video black (Y of BT.601)

struct Yuv {
  uint8_t y, u, v;
};

// Floor tiles: 0.5 m, with dark grout lines so that edges exist.
constexpr float kTile = 0.5f;
constexpr float kGrout = 0.015f;
// Beyond OmniRenderer::kMaxRange the floor is a flat grey; above the
// horizon are the walls of the room.
constexpr Yuv kFarFloor{105, 128, 128};
constexpr Yuv kAboveHorizon{190, 134, 120};

// The robot's pose for the floor texture, in float: the floor pass is the
// one loop over every pixel of the mirror, and float halves its width.
struct FloorPose {
  float x, y;      // viewpoint in the world [m]
  float cos_theta, sin_theta;
};

// The floor's texel at the body-frame floor point (bx, by): grout line or
// tile, and which of the two tile shades. Valid for floor points within
// ±2 km of the world origin (tile coordinates are offset by 4096 tiles to
// truncate without a libm floor()). Branch-free: the floor loop vectorizes.
struct FloorTexel {
  int grout;  // 0 or 1
  int odd;    // 0 or 1
};
inline FloorTexel FloorTexelAt(float bx, float by, const FloorPose& pose) {
  constexpr float kOffset = 4096.0f;
  const float qx = (pose.x + pose.cos_theta * bx - pose.sin_theta * by) * (1.0f / kTile) + kOffset;
  const float qy = (pose.y + pose.sin_theta * bx + pose.cos_theta * by) * (1.0f / kTile) + kOffset;
  const int ix = static_cast<int>(qx), iy = static_cast<int>(qy);
  const float fx = qx - static_cast<float>(ix), fy = qy - static_cast<float>(iy);
  return {static_cast<int>(fx < kGrout / kTile) | static_cast<int>(fy < kGrout / kTile), (ix + iy) & 1};
}
// Grout (70, 128, 128); tiles (120, 130, 126) and (150, 124, 132).
inline int TexelY(FloorTexel t) { return t.grout ? 70 : 120 + 30 * t.odd; }
inline int TexelU(FloorTexel t) { return t.grout ? 128 : 130 - 6 * t.odd; }
inline int TexelV(FloorTexel t) { return t.grout ? 128 : 126 + 6 * t.odd; }

// One vertical surface in the body frame: a convex prism (counter-clockwise
// footprint) or a cylinder, z in [z0, z1], with the face colours already
// shaded for this frame's light direction.
struct Surface {
  static constexpr int kMaxVertices = 8;
  bool cylinder = false;
  int vertices = 0;
  Eigen::Vector2d vertex[kMaxVertices];
  Eigen::Vector2d normal[kMaxVertices];  // outward, unnormalized: (b − a) turned clockwise
  double numerator[kMaxVertices] = {};   // normal · vertex (the viewpoint is the origin)
  Yuv edge_colour[kMaxVertices] = {};
  Eigen::Vector2d centre{0, 0};  // cylinder
  double radius = 0.0;
  double z0 = 0.0, z1 = 0.0;
  bool cap = true;  // draw the top face
  Yuv side{128, 128, 128}, top{128, 128, 128};
  Eigen::Vector2d light{1, 1};  // the light's (world (1, 1)) direction in the body frame: shades a cylinder
  // The rays that can meet it: azimuth in [azimuth_low, azimuth_high]
  // (unwrapped, high − low < 2π) and tan(elevation) in [tan_low, tan_high];
  // `everywhere` when the viewpoint is above its footprint.
  double azimuth_low = 0.0, azimuth_high = 0.0;
  double tan_low = 0.0, tan_high = 0.0;
  bool everywhere = false;
  bool visible = true;  // false: no ray can meet it (the viewpoint inside a cylinder)
  double nearest = 0.0;  // [m] horizontal distance from the viewpoint to its footprint
};

struct Hit {
  double t = kInfinity;  // along the (unit) ray
  Yuv colour{kBlack, 128, 128};
};

// World-frame geometry of a surface, before it is seen from a robot.
struct WorldSurface {
  bool cylinder = false;
  std::vector<Eigen::Vector2d> polygon;  // counter-clockwise
  Eigen::Vector2d centre{0, 0};
  double radius = 0.0;
  double z0 = 0.0, z1 = 0.0;
  bool cap = true;
  Yuv side{128, 128, 128}, top{128, 128, 128};
};

// A lifted pixel's ray as the renderer keeps it: in float. Out of line, so
// that the table and the reference round it alike (with GCC 12 -O3, the
// reference's inlined double → float → double round trip was seen to keep
// the double's bits, and 19 edge pixels of a frame then differed).
Eigen::Vector3f StoredRay(const Eigen::Vector3d& lifted);

// A box footprint, counter-clockwise.
std::vector<Eigen::Vector2d> BoxPolygon(double cx, double cy, double theta, double length, double width);

// `world` seen from the viewpoint (eye_x, eye_y) at height `eye_height`
// with heading theta: the body-frame surface with its edges' colours and
// the rays that can meet it.
Surface SeenFrom(const WorldSurface& world, double eye_x, double eye_y, double eye_height, double theta);

// The nearest point of `s` along the body-frame unit ray `d` from the
// viewpoint (0, 0, eye_height), or none (t = ∞).
Hit Intersect(const Eigen::Vector3d& d, double eye_height, const Surface& s);

// Intersect of many rays with one convex prism at once (the fast
// renderer's inner loop, several rays per instruction): ray k is
// (x[k], y[k], z[k]) as stored (float, widened to double as Intersect's
// caller does), t[k] is exactly the depth Intersect gives (kInfinity: none)
// and face[k] the face it meets (kNoFace when none), whose colour is
// PrismFaceColour — the same as Intersect's. Rays are taken kRayLanes at a
// time: x, y, z, t and face must hold n rounded up to a multiple of
// kRayLanes (the extra results are meaningless). Precondition: !s.cylinder.
constexpr int kRayLanes = 4;
constexpr int8_t kNoFace = -1;
constexpr int8_t kTopFace = Surface::kMaxVertices;           // entered through the top
constexpr int8_t kBottomFace = Surface::kMaxVertices + 1;    // through the bottom, looking up
// 0 .. vertices − 1: the side of edge i.
void IntersectPrism(const float* x, const float* y, const float* z, int n, double eye_height, const Surface& s,
                    double* t, int8_t* face);
inline Yuv PrismFaceColour(const Surface& s, int8_t face) {
  return face == kTopFace ? s.top : (face == kBottomFace ? s.side : s.edge_colour[face]);
}

}  // namespace omniform::sim::render
