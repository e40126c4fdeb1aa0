// The floor's appearance as a config key (`vision.floor_colors`): read and
// checked like every key, defaulting to the renderer's floor, and passed to
// the obstacle detector, where a non-default floor changes what is floor.
#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <cmath>
#include <cstdio>
#include <string>

#include "omniform/config/scenario_config.h"
#include "omniform/vision/catadioptric_camera.h"
#include "omniform/vision/obstacle_detector.h"
#include "omniform/vision/yuv_lut_segmenter.h"
#include "vision/rendered_scene_util.h"
#include "vision/vision_test_util.h"

namespace omniform::vision {
namespace {

constexpr double kPi = 3.14159265358979323846;

const char* kBase =
    "%YAML:1.0\nrobots:\n  - {id: 1, color: red}\nleader:\n  segments:\n"
    "    - {type: line, length_m: 1, speed_mps: 0.3}\n";

config::ScenarioConfig Load(const std::string& vision) {
  return config::LoadScenarioConfigFromString(std::string(kBase) + vision, "floor.yaml");
}

std::string ErrorOf(const std::string& vision) {
  try {
    Load(vision);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(FloorConfig, DefaultIsTodaysFloor) {
  const config::ScenarioConfig scenario = Load("");
  ASSERT_EQ(scenario.vision.floor_colors.size(), 1u);
  const config::ColorConfig& floor = scenario.vision.floor_colors[0];
  const config::ColorConfig expected = ObstacleDetectorParams{}.floor_colors.at(0);
  EXPECT_EQ(floor.name, expected.name);
  EXPECT_EQ(floor.y, (std::array<int, 2>{58, 172}));
  EXPECT_EQ(floor.u, (std::array<int, 2>{122, 138}));
  EXPECT_EQ(floor.v, (std::array<int, 2>{118, 134}));
  EXPECT_EQ(floor.y, expected.y);
  EXPECT_EQ(floor.u, expected.u);
  EXPECT_EQ(floor.v, expected.v);
  EXPECT_EQ(ObstacleDetectorParamsFromConfig(scenario.vision).floor_colors.size(), 1u);
}

TEST(FloorConfig, ReadsFloorColours) {
  const config::ScenarioConfig scenario =
      Load("vision:\n  floor_colors:\n    - {name: carpet, y: [20, 90], u: [95, 110], v: [100, 118]}\n"
           "    - {name: tape, y: [200, 255]}\n");
  ASSERT_EQ(scenario.vision.floor_colors.size(), 2u);
  EXPECT_EQ(scenario.vision.floor_colors[0].u, (std::array<int, 2>{95, 110}));
  EXPECT_EQ(scenario.vision.floor_colors[1].u, (std::array<int, 2>{0, 255})) << "an absent interval is all of it";
  EXPECT_EQ(ObstacleDetectorParamsFromConfig(scenario.vision).floor_colors[0].name, "carpet");
}

TEST(FloorConfig, UnknownAndOutOfRangeKeysAreRefused) {
  EXPECT_NE(ErrorOf("vision:\n  floor_colours: []\n").find("vision.floor_colours"), std::string::npos);
  EXPECT_NE(ErrorOf("vision:\n  floor_colors:\n    - {name: f, y: [0, 300]}\n").find("vision.floor_colors[0].y"),
            std::string::npos);
  EXPECT_NE(ErrorOf("vision:\n  floor_colors:\n    - {name: f, u: [140, 120]}\n").find("min <= max"), std::string::npos);
  EXPECT_NE(ErrorOf("vision:\n  floor_colors:\n    - {name: f, yuv: [1, 2, 3]}\n").find("vision.floor_colors[0].yuv"),
            std::string::npos)
      << "the floor has no paint colour";
  EXPECT_NE(ErrorOf("vision:\n  floor_colors:\n    - {y: [0, 9]}\n").find("name"), std::string::npos);
  EXPECT_NE(ErrorOf("vision:\n  floor_colors:\n    - {name: f}\n    - {name: f}\n").find("distinct"), std::string::npos);
  std::string nine = "vision:\n  floor_colors:\n";
  for (int i = 0; i < 9; ++i) nine += "    - {name: f" + std::to_string(i) + "}\n";
  EXPECT_NE(ErrorOf(nine).find("1..8"), std::string::npos);
  EXPECT_NE(ErrorOf("vision:\n  floor_colors: 3\n"), "");
}

// The renderer draws the floor (src/sim, OmniRenderer) that the default
// says: every floor pixel of noisy frames, at the frames' brightness
// changes, is floor for the default boxes. Truth: the renderer's clean
// 4:4:4 image, pixels of the tiles', the grout's or the far floor's colour.
TEST(FloorConfig, RenderedFloorIsFloorForTheDefault) {
  config::ScenarioConfig scenario = testing::Scenario({{0.1, 0.2, 0.3}, {1.5, 0.3, 0.0}});
  scenario.sensing.corruption_fraction = 0.0;
  scenario.obstacles.push_back(testing::Box(-1.0, 0.8, 0.4, 0.5, 0.5));
  const YuvLutSegmenter floor(DefaultFloorColors());
  sim::OmniRenderer renderer(scenario);  // the poses come from each world
  std::int64_t floor_pixels = 0, classified = 0;
  for (int tick = 0; tick < 6; ++tick) {
    config::ScenarioConfig placed = scenario;
    placed.robots[0].start.theta = 0.3 + tick;
    sim::SimWorld world(placed);
    omniform_msgs::frame_t frame;
    renderer.Render(1, world, tick, &frame);
    cv::Mat yuv;
    renderer.RenderYuv(1, world, &yuv);
    const auto is_floor = [](const cv::Vec3b& p) {
      return (p == cv::Vec3b(150, 124, 132)) || (p == cv::Vec3b(120, 130, 126)) || (p == cv::Vec3b(70, 128, 128)) ||
             (p == cv::Vec3b(105, 128, 128));
    };
    for (int r = 0; r < yuv.rows; ++r) {
      for (int c = 0; c + 1 < yuv.cols; c += 2) {
        // Both pixels of the pair on the floor: a pair that straddles an
        // obstacle's edge has a mixed chroma that is neither.
        if (!is_floor(yuv.at<cv::Vec3b>(r, c)) || !is_floor(yuv.at<cv::Vec3b>(r, c + 1))) continue;
        const std::uint8_t* pair = &frame.data[static_cast<std::size_t>((r * yuv.cols + c) * 2)];
        floor_pixels += 2;
        classified += floor.ClassOf(pair[0], pair[1], pair[3]) != 0;
        classified += floor.ClassOf(pair[2], pair[1], pair[3]) != 0;
      }
    }
  }
  ASSERT_GT(floor_pixels, 6 * 50000);
  std::printf("[ figures  ] rendered floor: %lld of %lld floor pixels classified floor by the default\n",
              static_cast<long long>(classified), static_cast<long long>(floor_pixels));
  // The bounds are ≥ 6σ of the noise beyond the brightest and darkest floor
  // at ±5 % gain: not one pixel may fall out.
  EXPECT_EQ(classified, floor_pixels);
}

// A hand-drawn floor: green carpet (Y 100, U 100, V 100) everywhere, and a
// patch of grey (the default floor's colour) on the floor between 0.8 and
// 1.0 m ahead, ±10° of forward.
std::vector<std::uint8_t> CarpetWithGreyPatch(const config::CameraParams& params) {
  const CatadioptricCamera camera(params);
  cv::Mat yuv(params.height, params.width, CV_8UC3, cv::Scalar(100, 100, 100));
  // Decided per YUYV pair (at the pair's centre), so that no pair mixes
  // the carpet's chroma with the grey's.
  for (int v = 0; v < params.height; ++v) {
    for (int u = 0; u + 1 < params.width; u += 2) {
      const auto ray = camera.Lift(Eigen::Vector2d(u + 0.5, v));
      if (!ray || !(ray->z() < 0.0)) continue;
      const double t = params.mount_height / -ray->z();
      const double x = t * ray->x(), y = t * ray->y();
      const double range = std::hypot(x, y), azimuth = std::atan2(y, x);
      if (range >= 0.8 && range <= 1.0 && std::abs(azimuth) <= 10.0 * kPi / 180.0) {
        yuv.at<cv::Vec3b>(v, u) = yuv.at<cv::Vec3b>(v, u + 1) = cv::Vec3b(120, 128, 128);
      }
    }
  }
  return testing::PackYuyv(yuv);
}

TEST(FloorConfig, NonDefaultFloorChangesWhatIsFloor) {
  const config::ScenarioConfig scenario =
      Load("vision:\n  floor_colors:\n    - {name: carpet, y: [80, 120], u: [92, 108], v: [92, 108]}\n");
  const config::RobotConfig& robot = scenario.robots[0];
  const std::vector<std::uint8_t> bytes = CarpetWithGreyPatch(robot.camera);
  const ImageView view = testing::View(bytes, robot.camera.width, robot.camera.height);
  ObstacleReading reading;

  // The default: the carpet is no floor, so "an obstacle" hides the floor at the robot's body.
  ObstacleDetector by_default(robot);
  ASSERT_EQ(by_default.Detect(view, {}, &reading), FrameStatus::kOk);
  EXPECT_TRUE(reading.valid);
  EXPECT_TRUE(reading.collision);

  // The carpet as the floor: the grey patch is the one obstacle, its near edge 0.8 m ahead.
  ObstacleDetector on_carpet(robot, ObstacleDetectorParamsFromConfig(scenario.vision));
  ASSERT_EQ(on_carpet.Detect(view, {}, &reading), FrameStatus::kOk);
  ASSERT_TRUE(reading.valid);
  EXPECT_FALSE(reading.collision);
  // ±½ pixel along the ray (1.2 cm at 1 m with this camera, obstacle_detector.h)
  // plus the patch drawn by whole pairs (up to one more pixel across the ray).
  EXPECT_NEAR(reading.distance, 0.8, 0.025);
  EXPECT_NEAR(reading.direction, 0.0, 10.0 * kPi / 180.0);

  // Carpet and grey both floor: nothing.
  config::VisionConfig both = scenario.vision;
  both.floor_colors.push_back(DefaultFloorColors()[0]);
  ObstacleDetector on_both(robot, ObstacleDetectorParamsFromConfig(both));
  ASSERT_EQ(on_both.Detect(view, {}, &reading), FrameStatus::kOk);
  EXPECT_FALSE(reading.valid);
}

}  // namespace
}  // namespace omniform::vision
