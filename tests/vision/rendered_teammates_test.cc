// The collar detector (TeammateDetector) on frames the simulator's renderer
// draws: the renderer and the vision cores must agree on the geometry.
#include "omniform/vision/teammate_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "omniform/vision/color_blob_extractor.h"
#include "vision/rendered_scene_util.h"

namespace omniform::vision {
namespace {

using testing::Scenario;

constexpr double kPi = 3.14159265358979323846;

// The bounds on clean rendered frames: bearing error <= 0.5° RMS,
// range error <= 3 % RMS for teammates within 2 m. Robot 1 at a random pose
// sees seven teammates (every other colour of the palette) at 0.6..2.0 m,
// 45° apart so that no collar hides another; 12 scenes.
TEST(RenderedTeammates, BearingAndRangeAgreeWithTheRenderersGeometry) {
  std::mt19937 rng(7);
  // One renderer and one detector for every scene (the renderer takes the
  // robots' poses from each scene's world).
  const config::ScenarioConfig scenario = Scenario(std::vector<config::Pose2>(8));
  sim::OmniRenderer renderer(scenario, {false, true, false});
  TeammateDetector detector(scenario.robots[0].camera, scenario.colors, TeammatesOf(scenario, 1));
  double bearing_squared = 0.0, range_squared = 0.0;
  int detections = 0, expected = 0;
  for (int scene = 0; scene < 12; ++scene) {
    const std::vector<config::Pose2> poses = testing::RingOfSevenTeammates(rng);
    const config::Pose2& me = poses[0];
    config::ScenarioConfig placed = scenario;
    for (std::size_t i = 0; i < poses.size(); ++i) placed.robots[i].start = poses[i];
    sim::SimWorld world(placed);
    omniform_msgs::frame_t frame;
    renderer.Render(1, world, scene, &frame);
    std::vector<Detection> found;
    ASSERT_EQ(detector.Detect(testing::View(frame), &found), ImageStatus::kOk);
    expected += 7;
    for (const Detection& d : found) {
      const Eigen::Vector2d truth = testing::ToBody(me, {poses[static_cast<std::size_t>(d.teammate - 1)].x,
                                                         poses[static_cast<std::size_t>(d.teammate - 1)].y});
      const double bearing_error = std::remainder(d.bearing - std::atan2(truth.y(), truth.x()), 2 * kPi);
      const double range_error = (d.range - truth.norm()) / truth.norm();
      bearing_squared += bearing_error * bearing_error;
      range_squared += range_error * range_error;
      ++detections;
    }
  }
  EXPECT_EQ(detections, expected) << "every teammate within 2 m seen";
  const double bearing_rms_deg = std::sqrt(bearing_squared / detections) * 180 / kPi;
  const double range_rms_pct = 100 * std::sqrt(range_squared / detections);
  EXPECT_LE(bearing_rms_deg, 0.5);
  EXPECT_LE(range_rms_pct, 3.0);
  std::printf("[ figures  ] rendered: bearing %.3f deg RMS, range %.2f %% RMS, %d/%d teammates\n", bearing_rms_deg,
              range_rms_pct, detections, expected);
}

// An obstacle taller than the viewpoint between robot 1 and robot 2 hides
// robot 2's collar: robot 2 is not reported (and is, without the obstacle).
TEST(RenderedTeammates, TeammateHiddenBehindAnObstacleIsNotReported) {
  config::ScenarioConfig scenario = Scenario({{0.0, 0.0, 0.0}, {1.6, 0.2, 0.0}, {-0.3, 1.2, 1.0}});
  const auto detect = [](const config::ScenarioConfig& s) {
    sim::SimWorld world(s);
    sim::OmniRenderer renderer(s);  // noise on
    omniform_msgs::frame_t frame;
    for (int64_t tick = 0;; ++tick) {
      if (renderer.CorruptionOf(1, tick) == sim::Corruption::kNone) {
        renderer.Render(1, world, tick, &frame);
        break;
      }
    }
    TeammateDetector detector(s.robots[0].camera, s.colors, TeammatesOf(s, 1));
    std::vector<Detection> found;
    EXPECT_EQ(detector.Detect(testing::View(frame), &found), ImageStatus::kOk);
    std::vector<int> robots;
    for (const Detection& d : found) robots.push_back(d.teammate);
    return robots;
  };
  EXPECT_EQ(detect(scenario), (std::vector<int>{2, 3}));
  scenario.obstacles.push_back(testing::Box(0.8, 0.1, 0.0, 0.2, 0.8, 0.5));
  EXPECT_EQ(detect(scenario), (std::vector<int>{3}));
}

}  // namespace
}  // namespace omniform::vision
