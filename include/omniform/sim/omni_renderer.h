#pragma once
// OmniRenderer: the image each robot's omnidirectional camera sees
// (docs/DESIGN.md "Simulator"), drawn from the SimWorld's geometry.
//
// Camera: the single-viewpoint unified model with cv::omnidir's calibration
// (vision::CatadioptricCamera, whose body/camera frames this uses), at the
// robot's camera.mount_height on its vertical axis. Scene: a textured floor
// (0.5 m tiles with dark grout lines, so that edges exist), static obstacles
// as vertical prisms of their height (boxes, walls, polygons) and cylinders
// (discs), each face shaded by its normal so that face boundaries are edges;
// the movable objects as boxes; every other truck as a dark chassis box of
// kChassisHeight and its collar, a vertical cylindrical band of the robot's
// colour (collar radius, band_height centred at collar height) or, for a
// two-band collar (RobotConfig::collar_bands), the same cylinder split at
// the collar height into an upper band of collar_bands[0] and a lower band
// of collar_bands[1], each band_height / 2 tall; the robot's
// own chassis and collar are masked (black), as a real mirror image shows
// the robot's own body. Every pixel is the nearest surface along its exact
// ray, so occlusion is real: a collar behind an obstacle or a truck is not
// drawn. Outside the mirror's image circle the frame is black.
//
// Then, as a frame grabber on the analog link would deliver it: brightness
// varies from frame to frame, Gaussian pixel noise, and a fraction
// sensing.corruption_fraction of frames is corrupted — tearing (the lower part
// shifted sideways), snow, colour bleeding (chroma smeared sideways), lost
// sync (the picture rolled vertically with a black bar) — or dropped.
// Output YUYV (4:2:2, Y0 U Y1 V) by default, or BGR.
//
// Deterministic: the same world, robot, tick and seed give the same bytes.
//
// Cost (a frame is rendered per robot per tick, so it must be cheap): the camera is rigid on
// the truck and the floor is a plane a fixed height below it, so each
// pixel's ray, where it meets the floor in the body frame, and which pixels
// show the robot's own body are constants, computed once per camera
// geometry (robots whose cameras and own bodies are alike share one set of
// tables: built once, and one copy in the cache); a frame is a rigid
// transform and a texture lookup per floor pixel. The pixels are also
// indexed by azimuth and elevation, so that each surface is tested, with
// the exact ray test, only on the pixels whose rays can meet it (a prism's
// four rays at a time, render::IntersectPrism). Noise and snow come from
// tables drawn once, read at a per-frame seeded offset; brightness, noise
// and YUYV packing are one pass. The floor and the ray test are also built
// for AVX2 and x86-64-v4 and chosen at run time (the same IEEE operations,
// no FMA: the same bytes). Render may be called concurrently for different
// robots (each robot's buffers are its own; the tables are read only),
// never twice at once for the same robot.
//
// The reference (RendererOptions::exhaustive) lifts every pixel, meets the
// floor and every surface with the same functions, and keeps the nearest:
// the fast renderer equals it to the byte.
// Units: metres, radians, pixels.

#include <opencv2/core.hpp>

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "omniform/config/scenario_config.h"
#include "omniform/messages/messages.h"
#include "omniform/sim/sim_world.h"

namespace omniform::sim {

enum class Corruption { kNone, kTearing, kSnow, kColorBleeding, kLostSync, kDropped };
std::string ToString(Corruption corruption);
/// The pose_truth_t FRAME_* value of `corruption` (FRAME_CLEAN for kNone).
int8_t FrameCorruptionCode(Corruption corruption);

struct RendererOptions {
  bool bgr = false;       ///< output BGR instead of YUYV
  bool clean = false;     ///< no noise, no brightness change, no corruption (tests, truth)
  bool exhaustive = false;  ///< test every object on every pixel, rays recomputed: the reference
};

struct RenderResult {
  Corruption corruption = Corruption::kNone;
  bool dropped() const { return corruption == Corruption::kDropped; }
};

class OmniRenderer {
 public:
  static constexpr double kChassisHeight = 0.15;  ///< [m] drawn height of a truck's body
  static constexpr double kMaxRange = 30.0;       ///< [m] farther surfaces are not drawn

  /// Throws std::invalid_argument for a camera the model refuses.
  OmniRenderer(const config::ScenarioConfig& scenario, RendererOptions options = {});
  ~OmniRenderer();

  /// Draws what robot `robot` (1..n) sees now into `frame` (width, height,
  /// format, size, data). `tick` seeds the frame's noise and corruption.
  RenderResult Render(int robot, const SimWorld& world, int64_t tick, omniform_msgs::frame_t* frame);

  /// Whether, and how, robot's frame of `tick` is corrupted (what Render
  /// will do to it), without drawing it.
  Corruption CorruptionOf(int robot, int64_t tick) const;

  /// The clean image as planar-per-pixel YUV (CV_8UC3: Y, U, V), before
  /// chroma subsampling, noise and corruption.
  void RenderYuv(int robot, const SimWorld& world, cv::Mat* yuv);

 private:
  struct CameraTables;
  struct Camera;
  struct Scene;
  Scene BuildScene(int robot, const SimWorld& world) const;
  /// The clean image of `scene` into the camera's Y, U, V planes.
  void Draw(Camera& camera, const Scene& scene) const;
  void Shade(Camera& camera, const Scene& scene) const;
  void ShadeExhaustive(Camera& camera, const Scene& scene) const;
  void Corrupt(Corruption corruption, std::mt19937_64& rng, Camera& camera) const;

  config::ScenarioConfig scenario_;
  RendererOptions options_;
  std::vector<std::unique_ptr<Camera>> cameras_;  // per robot
  struct StaticSurfaces;
  std::unique_ptr<StaticSurfaces> obstacles_;     // the static obstacles, world frame, built once
  std::vector<int8_t> noise_;                     // N(0, pixel_noise), read at a per-frame offset
  std::vector<uint8_t> snow_;                     // uniform bytes, read at per-frame offsets
};

}  // namespace omniform::sim
