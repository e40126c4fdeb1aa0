// The carried box of §VI-B.4 in the obstacle detector (obstacle_detector.h,
// carried_regions; CarriedObjectRegions from the config): the box pressed
// against the bumper is neither an obstacle nor a collision for a robot that
// knows it carries it, and still both for one that does not; an obstacle
// elsewhere is seen as before. Frames drawn by the simulator's renderer.
#include "omniform/vision/obstacle_detector.h"

#include <gtest/gtest.h>

#include <cmath>

#include "omniform/sim/omni_renderer.h"
#include "omniform/sim/sim_world.h"
#include "vision/rendered_scene_util.h"

namespace omniform::vision {
namespace {

using testing::Box;
using testing::NoisyFrame;
using testing::Scenario;

constexpr double kPi = 3.14159265358979323846;

// paper_box.yaml's box (0.4 m × 0.6 m, 0.12 m high) 1 cm off robot 1's
// front bumper, the robot at (1, 2) heading 30°.
config::ScenarioConfig BoxAhead(bool carried) {
  const config::Pose2 pose{1.0, 2.0, kPi / 6};
  config::ScenarioConfig scenario = Scenario({pose});
  config::ObjectConfig box;
  const double ahead = 0.25 + 0.01 + 0.2;
  box.x = pose.x + ahead * std::cos(pose.theta);
  box.y = pose.y + ahead * std::sin(pose.theta);
  box.theta = pose.theta;
  box.length = 0.4;
  box.width = 0.6;
  box.height = 0.12;
  box.mass = 0.5;
  box.carried = carried;
  scenario.objects = {box};
  return scenario;
}

TEST(CarriedObject, RegionIsTheBoxInTheRobotsStartFrameGrownByTheMargin) {
  const config::ScenarioConfig scenario = BoxAhead(true);
  const auto regions = CarriedObjectRegions(scenario, 1);
  ASSERT_EQ(regions.size(), 1u);
  ASSERT_EQ(regions[0].size(), 4u);
  // Body frame: x from 0.26 − 0.1 to 0.66 + 0.1, y within ±(0.3 + 0.1).
  for (const auto& corner : regions[0]) {
    EXPECT_NEAR(std::abs(corner.x() - 0.46), 0.3, 1e-9);
    EXPECT_NEAR(std::abs(corner.y()), 0.4, 1e-9);
  }
  EXPECT_TRUE(InConvexRegion(regions[0], {0.3, 0.0}));
  EXPECT_TRUE(InConvexRegion(regions[0], {0.75, 0.39}));  // near the far corner
  EXPECT_FALSE(InConvexRegion(regions[0], {0.1, 0.0}));
  EXPECT_FALSE(InConvexRegion(regions[0], {0.5, 0.45}));
  // Not carried: no region; no such robot: the config's error.
  EXPECT_TRUE(CarriedObjectRegions(BoxAhead(false), 1).empty());
  EXPECT_THROW(CarriedObjectRegions(scenario, 2), std::invalid_argument);
}

TEST(CarriedObject, BoxAgainstTheBumperIsNoObstacleForTheRobotThatCarriesIt) {
  const config::ScenarioConfig scenario = BoxAhead(true);
  sim::SimWorld world(scenario);
  ObstacleDetectorParams carrying;
  carrying.carried_regions = CarriedObjectRegions(scenario, 1);
  ObstacleDetector knows(scenario.robots[0], carrying);
  ObstacleDetector does_not_know(scenario.robots[0]);
  for (int64_t tick = 1; tick <= 5; ++tick) {
    const omniform_msgs::frame_t frame = NoisyFrame(scenario, world, tick);
    ObstacleReading reading;
    ASSERT_EQ(knows.Detect(testing::View(frame), {}, &reading), FrameStatus::kOk);
    EXPECT_FALSE(reading.valid) << "tick " << tick << ": obstacle at " << reading.nearest.transpose();
    EXPECT_FALSE(reading.collision) << "tick " << tick;
    // Positive control: the same frame, the box not known: a collision at the bumper.
    ASSERT_EQ(does_not_know.Detect(testing::View(frame), {}, &reading), FrameStatus::kOk);
    EXPECT_TRUE(reading.valid);
    EXPECT_TRUE(reading.collision) << "tick " << tick;
    EXPECT_LT(reading.distance, 0.4);
  }
}

TEST(CarriedObject, AnObstacleOutsideTheGraspIsStillSeen) {
  // A 0.3 m high box 0.7 m to the robot's left (its face at 0.55 m), clear of
  // the grasp region: seen at its face, and no collision.
  config::ScenarioConfig scenario = BoxAhead(true);
  const double theta = kPi / 6;
  const double left = 0.7;
  scenario.obstacles.push_back(
      Box(1.0 - left * std::sin(theta), 2.0 + left * std::cos(theta), theta, 0.6, 0.3));
  sim::SimWorld world(scenario);
  ObstacleDetectorParams carrying;
  carrying.carried_regions = CarriedObjectRegions(scenario, 1);
  ObstacleDetector detector(scenario.robots[0], carrying);
  const omniform_msgs::frame_t frame = NoisyFrame(scenario, world, 1);
  ObstacleReading reading;
  ASSERT_EQ(detector.Detect(testing::View(frame), {}, &reading), FrameStatus::kOk);
  ASSERT_TRUE(reading.valid);
  EXPECT_NEAR(reading.distance, 0.55, 0.05);
  EXPECT_GT(reading.nearest.y(), 0.4);  // to the left
  EXPECT_FALSE(reading.collision);
}

TEST(CarriedObject, RefusesARegionOfFewerThanThreeVertices) {
  const config::ScenarioConfig scenario = BoxAhead(true);
  ObstacleDetectorParams params;
  params.carried_regions = {{{0.3, 0.0}, {0.5, 0.0}}};
  EXPECT_THROW(ObstacleDetector(scenario.robots[0], params), std::invalid_argument);
}

}  // namespace
}  // namespace omniform::vision
