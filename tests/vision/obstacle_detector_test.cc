// The obstacle and collision detectors on frames the simulator's renderer
// draws (noise on, corruption off), against the scene's own geometry.
#include "omniform/vision/obstacle_detector.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "omniform/vision/catadioptric_camera.h"
#include "omniform/vision/color_blob_extractor.h"
#include "omniform/vision/teammate_detector.h"
#include "vision/rendered_scene_util.h"

namespace omniform::vision {
namespace {

using testing::Box;
using testing::NoisyFrame;
using testing::BoxCorners;
using testing::NearestOnPolygon;
using testing::Scenario;
using testing::ToBody;

constexpr double kPi = 3.14159265358979323846;

// The bound: obstacle distance within 5 cm of the truth for an
// obstacle within 1 m. One box (0.4 x 0.8 m, 0.3 m high, centred at the
// origin); robot 1 placed at 0.5..1.0 m from one of its faces, with eight
// headings, so that the box is seen in eight directions of the body frame
// (and near its corners from two faces). Truth: the box's nearest point.
TEST(ObstacleDetector, DistanceWithinFiveCentimetresOfBoxesWithinOneMetre) {
  config::ScenarioConfig scenario = Scenario({{0.0, 0.0, 0.0}});
  scenario.obstacles.push_back(Box(0.0, 0.0, 0.0, 0.4, 0.8));
  scenario.sensing.corruption_fraction = 0.0;
  sim::OmniRenderer renderer(scenario);  // noise on; the robots' poses come from each world
  ObstacleDetector detector(scenario.robots[0]);
  double worst = 0.0, sum_squared = 0.0;
  int count = 0;
  for (int k = 0; k < 24; ++k) {
    const double distance = 0.5 + 0.5 * ((k * 5) % 8) / 7.0;
    const double along = 0.25 * std::sin(1.7 * k);  // where along the face the robot stands
    // Faces: x = -0.2 (k % 3 == 0), y = +0.4 (1), x = +0.2 (2).
    config::Pose2 pose{-0.2 - distance, along, 0.0};
    if (k % 3 == 1) pose = {along * 0.6, 0.4 + distance, 0.0};
    if (k % 3 == 2) pose = {0.2 + distance, -along, 0.0};
    pose.theta = k * kPi / 4 + 0.1;
    config::ScenarioConfig placed = scenario;
    placed.robots[0].start = pose;
    sim::SimWorld world(placed);
    omniform_msgs::frame_t frame;
    renderer.Render(1, world, k, &frame);
    ObstacleReading reading;
    ASSERT_EQ(detector.Detect(testing::View(frame), {}, &reading), FrameStatus::kOk);
    const Eigen::Vector2d truth = ToBody(pose, NearestOnPolygon({pose.x, pose.y}, BoxCorners(scenario.obstacles[0])));
    ASSERT_TRUE(reading.valid) << "placement " << k;
    const double error = reading.distance - truth.norm();
    EXPECT_LE(std::abs(error), 0.05) << "box at " << truth.norm() << " m, bearing " << std::atan2(truth.y(), truth.x());
    // The nearest point itself, not only its distance (where the face is
    // perpendicular to the ray the point may slide along it as far as the
    // distance allows: sqrt(2 * 1 m * 5 cm) = 0.32 m at worst; it stays far closer).
    EXPECT_LE((reading.nearest - truth).norm(), 0.12) << "placement " << k;
    EXPECT_NEAR(reading.direction, std::atan2(reading.nearest.y(), reading.nearest.x()), 1e-12);
    worst = std::max(worst, std::abs(error));
    sum_squared += error * error;
    ++count;
  }
  std::printf("[ figures  ] obstacle distance: %d placements at 0.5-1.0 m, RMS error %.4f m, worst %.4f m\n", count,
              std::sqrt(sum_squared / count), worst);
}

TEST(ObstacleDetector, WallAndDiscAtKnownDistances) {
  config::ScenarioConfig scenario = Scenario({{0.0, 0.0, 0.0}});
  config::ObstacleConfig wall;
  wall.type = config::ObstacleType::kWall;
  wall.from = {-1.5, 0.85};
  wall.to = {1.5, 0.85};
  wall.thickness = 0.1;  // near face at y = 0.80
  scenario.obstacles.push_back(wall);
  config::ObstacleConfig disc;
  disc.type = config::ObstacleType::kDisc;
  disc.x = -0.9;
  disc.y = -0.4;
  disc.radius = 0.25;  // nearest at |c| − r = 0.735 m
  scenario.obstacles.push_back(disc);
  sim::SimWorld world(scenario);
  const omniform_msgs::frame_t frame = NoisyFrame(scenario, world, 3);
  ObstacleDetector detector(scenario.robots[0]);
  ObstacleReading reading;
  ASSERT_EQ(detector.Detect(testing::View(frame), {}, &reading), FrameStatus::kOk);
  ASSERT_TRUE(reading.valid);
  const double disc_distance = std::hypot(-0.9, -0.4) - 0.25;
  EXPECT_NEAR(reading.distance, disc_distance, 0.05);
  EXPECT_NEAR(reading.direction, std::atan2(-0.4, -0.9), 0.05);
  // The wall along the rays that see it: straight left, the contact at 0.80 m.
  const int left = detector.Params().num_rays / 4;
  ASSERT_TRUE(detector.RayDistances()[static_cast<std::size_t>(left)].has_value());
  EXPECT_NEAR(*detector.RayDistances()[static_cast<std::size_t>(left)], 0.80, 0.05);
  EXPECT_FALSE(reading.collision);
}

// The floor's own edges (grout lines, light and dark tiles) are no
// obstacle: a robot driving about an empty floor sees none in any frame.
TEST(ObstacleDetector, TiledFloorAloneIsNoObstacle) {
  config::ScenarioConfig scenario = Scenario({{0.07, 0.11, 0.3}});
  scenario.sensing.corruption_fraction = 0.0;
  sim::SimWorld world(scenario);
  sim::OmniRenderer renderer(scenario);
  ObstacleDetector detector(scenario.robots[0]);
  world.SetCommand(1, {0.6, 0.5});
  int false_obstacles = 0;
  for (int tick = 0; tick < 60; ++tick) {
    world.Step(0.05);
    omniform_msgs::frame_t frame;
    renderer.Render(1, world, tick, &frame);
    ObstacleReading reading;
    ASSERT_EQ(detector.Detect(testing::View(frame), {}, &reading), FrameStatus::kOk);
    false_obstacles += reading.valid;
    EXPECT_FALSE(reading.collision);
    EXPECT_EQ(reading.distance, detector.Params().max_range);
  }
  EXPECT_EQ(false_obstacles, 0);
}

TEST(ObstacleDetector, CollisionFlagWhenAnObstacleTouchesTheFootprint) {
  // Footprint 0.5 x 0.3 m: the front bumper at x = 0.25. A box face at 0.28 m
  // (3 cm off the bumper, inside the 5 cm margin; its base is hidden by the
  // chassis) is a collision; one at 0.45 m is not, unless the margin is
  // widened past its 0.20 m.
  for (const auto& [face, collision] : {std::pair{0.28, true}, {0.45, false}}) {
    config::ScenarioConfig scenario = Scenario({{0.0, 0.0, 0.0}});
    scenario.obstacles.push_back(Box(face + 0.2, 0.0, 0.0, 0.4, 1.0));
    sim::SimWorld world(scenario);
    const omniform_msgs::frame_t frame = NoisyFrame(scenario, world, 1);
    ObstacleDetector detector(scenario.robots[0]);
    ObstacleReading reading;
    ASSERT_EQ(detector.Detect(testing::View(frame), {}, &reading), FrameStatus::kOk);
    ASSERT_TRUE(reading.valid);
    EXPECT_EQ(reading.collision, collision) << "face at " << face;
    EXPECT_NEAR(reading.footprint_clearance, collision ? 0.0 : face - 0.25, 0.05);
    EXPECT_LE(reading.distance, face + 0.05);
    if (!collision) {
      // The same visible face (0.20 m off the bumper) with a 0.25 m margin.
      ObstacleDetectorParams wide;
      wide.collision_margin = 0.25;
      ObstacleDetector wide_detector(scenario.robots[0], wide);
      ASSERT_EQ(wide_detector.Detect(testing::View(frame), {}, &reading), FrameStatus::kOk);
      EXPECT_TRUE(reading.collision);
    }
  }
}

// Teammates' trucks and collars are masked where the collar detector saw
// them; without the mask the chassis is an obstacle at its face.
TEST(ObstacleDetector, TeammateIsNoObstacleWhenItsCollarIsSeen) {
  config::ScenarioConfig scenario = Scenario({{0.0, 0.0, 0.0}, {1.1, 0.3, 0.5}, {-0.4, -1.3, 2.0}});
  sim::SimWorld world(scenario);
  const omniform_msgs::frame_t frame = NoisyFrame(scenario, world, 2);
  TeammateDetector teammates(scenario.robots[0].camera, scenario.colors, TeammatesOf(scenario, 1));
  std::vector<Detection> detections;
  ASSERT_EQ(teammates.Detect(testing::View(frame), &detections), ImageStatus::kOk);
  ASSERT_EQ(detections.size(), 2u);
  std::vector<Eigen::Vector2d> axes;
  for (const Detection& d : detections) axes.emplace_back(d.range * std::cos(d.bearing), d.range * std::sin(d.bearing));
  ObstacleDetector detector(scenario.robots[0]);
  ObstacleReading masked, unmasked;
  ASSERT_EQ(detector.Detect(testing::View(frame), axes, &masked), FrameStatus::kOk);
  EXPECT_FALSE(masked.valid);
  ASSERT_EQ(detector.Detect(testing::View(frame), {}, &unmasked), FrameStatus::kOk);
  ASSERT_TRUE(unmasked.valid);
  EXPECT_LT((unmasked.nearest - Eigen::Vector2d(1.1, 0.3)).norm(), 0.35) << "the nearer truck's chassis";
}

// The paper's leader-following start (Figs. 16–17): the leader's truck 0.6 m
// ahead, 0.10 m between the bumpers, so that its chassis hides the floor
// from the follower's very first visible sample on; and a teammate 0.6 m
// beside. Neither is an obstacle or a collision once their collars are
// seen, over several noise draws (the JPEG path is in jpeg_frames_test).
TEST(ObstacleDetector, TeammateRightAheadOrBesideIsNeitherObstacleNorCollision) {
  for (const config::Pose2& teammate : {config::Pose2{0.6, 0.0, 0.0}, config::Pose2{0.0, 0.6, 0.0},
                                        config::Pose2{0.0, -0.6, 0.3}, config::Pose2{0.55, 0.2, -0.4}}) {
    config::ScenarioConfig scenario = Scenario({{0.0, 0.0, 0.0}, teammate});
    sim::SimWorld world(scenario);
    ObstacleDetector detector(scenario.robots[0]);
    TeammateDetector teammates(scenario.robots[0].camera, scenario.colors, TeammatesOf(scenario, 1));
    for (int64_t tick = 1; tick <= 5; ++tick) {
      const omniform_msgs::frame_t frame = NoisyFrame(scenario, world, tick);
      std::vector<Detection> detections;
      ASSERT_EQ(teammates.Detect(testing::View(frame), &detections), ImageStatus::kOk);
      ASSERT_EQ(detections.size(), 1u) << "teammate at " << teammate.x << ", " << teammate.y;
      const std::vector<Eigen::Vector2d> axes{
          {detections[0].range * std::cos(detections[0].bearing), detections[0].range * std::sin(detections[0].bearing)}};
      ObstacleReading reading;
      ASSERT_EQ(detector.Detect(testing::View(frame), axes, &reading), FrameStatus::kOk);
      EXPECT_FALSE(reading.collision) << "teammate at " << teammate.x << ", " << teammate.y << " tick " << tick;
      EXPECT_FALSE(reading.valid) << "teammate at " << teammate.x << ", " << teammate.y << ": obstacle at "
                                  << reading.nearest.transpose();
    }
    // Positive control: without the teammate's axis its chassis is an
    // obstacle, and right ahead a collision (its base hides the floor at the bumper).
    ObstacleReading unmasked;
    ASSERT_EQ(detector.Detect(testing::View(NoisyFrame(scenario, world, 1)), {}, &unmasked), FrameStatus::kOk);
    EXPECT_TRUE(unmasked.valid);
    if (teammate.x == 0.6) {
      EXPECT_TRUE(unmasked.collision);
    }
  }
}

// Angular support: a streak one pixel wide along one ray (what a JPEG
// artefact that passes the run test looks like) is no obstacle; the same
// streak 7 px wide, seen by several neighbouring rays, is one, at its start.
TEST(ObstacleDetector, OneRayWideStreakIsNoObstacleAWiderOneIs) {
  config::ScenarioConfig scenario = Scenario({{0.07, 0.11, 0.3}});
  scenario.sensing.corruption_fraction = 0.0;
  sim::SimWorld world(scenario);
  sim::OmniRenderer renderer(scenario, {false, true, false});
  omniform_msgs::frame_t clean;
  renderer.Render(1, world, 0, &clean);
  const CatadioptricCamera camera(scenario.robots[0].camera);
  ObstacleDetector detector(scenario.robots[0]);
  const int ray = 61;  // azimuth 30.5°
  const double azimuth = 2 * kPi * ray / detector.Params().num_rays;
  for (const int half_width : {0, 3}) {
    omniform_msgs::frame_t frame = clean;
    for (double range = 1.0; range < 2.0; range += 0.002) {
      const auto pixel = camera.Project({range * std::cos(azimuth), range * std::sin(azimuth), -0.4});
      ASSERT_TRUE(pixel.has_value());
      const Eigen::Vector2d across(-std::sin(azimuth), -std::cos(azimuth));  // image axes: u right, v down
      for (int k = -half_width; k <= half_width; ++k) {
        const Eigen::Vector2d p = *pixel + k * across;
        const std::size_t at = 2 * (static_cast<std::size_t>(std::lround(p.y())) * 640 + static_cast<std::size_t>(std::lround(p.x())));
        frame.data[at] = 30;  // black: no floor
      }
    }
    ObstacleReading reading;
    ASSERT_EQ(detector.Detect(testing::View(frame), {}, &reading), FrameStatus::kOk);
    if (half_width == 0) {
      EXPECT_FALSE(reading.valid) << "a one-pixel streak at " << reading.distance << " m";
    } else {
      ASSERT_TRUE(reading.valid);
      EXPECT_NEAR(reading.distance, 1.0, 0.05);
      EXPECT_NEAR(reading.direction, azimuth, 0.03);
    }
  }
}

TEST(ObstacleDetector, FrameOfTheWrongSizeOrBufferGivesANotValidReading) {
  const config::ScenarioConfig scenario = Scenario({{0.0, 0.0, 0.0}});
  ObstacleDetector detector(scenario.robots[0]);
  std::vector<std::uint8_t> bytes(320 * 240 * 2, 128);
  ObstacleReading reading;
  EXPECT_EQ(detector.Detect({bytes.data(), bytes.size(), 320, 240, PixelFormat::kYuyv}, {}, &reading),
            FrameStatus::kWrongSize);
  EXPECT_FALSE(reading.valid);
  EXPECT_EQ(detector.Detect({bytes.data(), bytes.size(), 640, 480, PixelFormat::kYuyv}, {}, &reading),
            FrameStatus::kBadBuffer);
  EXPECT_FALSE(reading.valid);
  EXPECT_EQ(detector.Detect({nullptr, 0, 640, 480, PixelFormat::kYuyv}, {}, &reading), FrameStatus::kBadBuffer);
  // An all-black frame of the right size: nothing is floor, so the whole
  // ring round the body is "obstacle" touching the robot — a collision.
  std::vector<std::uint8_t> black(640 * 480 * 2);
  for (std::size_t i = 0; i < black.size(); i += 2) {
    black[i] = 16;
    black[i + 1] = 128;
  }
  ASSERT_EQ(detector.Detect({black.data(), black.size(), 640, 480, PixelFormat::kYuyv}, {}, &reading),
            FrameStatus::kOk);
  EXPECT_TRUE(reading.valid);
  EXPECT_TRUE(reading.collision);
  EXPECT_NEAR(reading.distance, 0.15, 1e-9) << "the footprint's nearest side";
}

TEST(ObstacleDetector, RefusesBadParameters) {
  const config::RobotConfig robot;
  ObstacleDetectorParams params;
  params.num_rays = 4;
  EXPECT_THROW({ ObstacleDetector d(robot, params); }, std::invalid_argument);
  params = {};
  params.body_height = 0.5;
  try {
    ObstacleDetector d(robot, params);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("body_height"), std::string::npos);
  }
}

}  // namespace
}  // namespace omniform::vision
