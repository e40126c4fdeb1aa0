// The catadioptric renderer against cv::omnidir's own projection, and its
// occlusion, masking, determinism and corruption.
#include "omniform/sim/omni_renderer.h"

#include <gtest/gtest.h>
#include <opencv2/ccalib/omnidir.hpp>

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace omniform::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

config::ScenarioConfig Scenario() {
  config::ScenarioConfig scenario;
  scenario.run.physics_step = 0.002;
  scenario.run.seed = 5;
  config::ColorConfig red;
  red.name = "red";
  red.yuv = {80, 90, 220};
  config::ColorConfig green;
  green.name = "green";
  green.yuv = {120, 60, 60};
  scenario.colors = {red, green};
  config::RobotConfig one;
  one.id = 1;
  one.color = "red";
  one.start = {0, 0, 0.3};
  config::RobotConfig two;
  two.id = 2;
  two.color = "green";
  two.start = {1.2, 0.5, -1.0};
  scenario.robots = {one, two};
  return scenario;
}

// Pixels of robot 1's clean image that show robot 2's collar (its chroma).
std::vector<cv::Point> CollarPixels(const cv::Mat& yuv) {
  std::vector<cv::Point> pixels;
  for (int v = 0; v < yuv.rows; ++v) {
    for (int u = 0; u < yuv.cols; ++u) {
      const cv::Vec3b p = yuv.at<cv::Vec3b>(v, u);
      if (p[1] == 60 && p[2] == 60) pixels.emplace_back(u, v);
    }
  }
  return pixels;
}

cv::Point2d Centroid(const std::vector<cv::Point>& pixels) {
  cv::Point2d sum(0, 0);
  for (const auto& p : pixels) sum += cv::Point2d(p.x, p.y);
  return sum / static_cast<double>(pixels.size());
}

TEST(OmniRenderer, CollarIsDrawnWhereCvOmnidirProjectsIt) {
  const config::ScenarioConfig scenario = Scenario();
  SimWorld world(scenario);
  OmniRenderer renderer(scenario, {false, true, false});
  cv::Mat yuv;
  renderer.RenderYuv(1, world, &yuv);
  const std::vector<cv::Point> drawn = CollarPixels(yuv);
  ASSERT_GT(drawn.size(), 20u);

  // The same collar projected by OpenCV: dense points on the half of the
  // band that faces the viewpoint, in robot 1's camera frame.
  const config::RobotConfig& me = scenario.robots[0];
  const config::RobotConfig& other = scenario.robots[1];
  const double c = std::cos(me.start.theta), s = std::sin(me.start.theta);
  const double bx = c * (other.start.x - me.start.x) + s * (other.start.y - me.start.y);
  const double by = -s * (other.start.x - me.start.x) + c * (other.start.y - me.start.y);
  std::vector<cv::Point3d> points;
  const double facing = std::atan2(-by, -bx);
  for (int i = 0; i <= 600; ++i) {
    const double a = facing - kPi / 2 + kPi * i / 600.0;
    const double x = bx + other.collar.radius * std::cos(a), y = by + other.collar.radius * std::sin(a);
    // Visible only where the outward normal faces the viewpoint.
    if (std::cos(a) * -x + std::sin(a) * -y <= 0) continue;
    for (int k = 0; k <= 60; ++k) {
      const double z = other.collar.height - other.collar.band_height / 2 + other.collar.band_height * k / 60.0;
      points.emplace_back(x, -y, -(z - me.camera.mount_height));  // body -> camera: (x, -y, -z)
    }
  }
  const cv::Matx33d K(me.camera.fx, me.camera.skew, me.camera.cx, 0, me.camera.fy, me.camera.cy, 0, 0, 1);
  const cv::Vec4d D(0, 0, 0, 0);
  std::vector<cv::Point2d> projected;
  cv::omnidir::projectPoints(points, projected, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, me.camera.xi, D);
  std::set<std::pair<int, int>> covered;
  for (const auto& p : projected) covered.insert({static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))});
  std::vector<cv::Point> expected;
  for (const auto& [u, v] : covered) expected.emplace_back(u, v);
  const cv::Point2d a = Centroid(drawn), b = Centroid(expected);
  EXPECT_LT(std::hypot(a.x - b.x, a.y - b.y), 1.0) << "drawn " << a << " projected " << b;
  EXPECT_NEAR(static_cast<double>(expected.size()), static_cast<double>(drawn.size()), 0.2 * static_cast<double>(expected.size()));
}

TEST(OmniRenderer, CollarBehindAnObstacleIsNotDrawn) {
  config::ScenarioConfig scenario = Scenario();
  config::ObstacleConfig box;
  box.type = config::ObstacleType::kBox;
  box.x = 0.6;
  box.y = 0.25;
  box.length = 0.3;
  box.width = 0.3;
  box.height = 0.5;  // taller than the collar and the viewpoint
  scenario.obstacles.push_back(box);
  SimWorld world(scenario);
  OmniRenderer renderer(scenario, {false, true, false});
  cv::Mat yuv;
  renderer.RenderYuv(1, world, &yuv);
  EXPECT_TRUE(CollarPixels(yuv).empty());
  // Robot 2 still sees robot 1's collar from the other side? Also hidden.
  renderer.RenderYuv(2, world, &yuv);
  int red = 0;
  for (int v = 0; v < yuv.rows; ++v)
    for (int u = 0; u < yuv.cols; ++u) red += yuv.at<cv::Vec3b>(v, u)[1] == 90 && yuv.at<cv::Vec3b>(v, u)[2] == 220;
  EXPECT_EQ(0, red);
}

TEST(OmniRenderer, OwnBodyIsMaskedAndOutsideTheMirrorIsBlack) {
  const config::ScenarioConfig scenario = Scenario();
  SimWorld world(scenario);
  OmniRenderer renderer(scenario, {false, true, false});
  cv::Mat yuv;
  renderer.RenderYuv(1, world, &yuv);
  const config::CameraParams& cam = scenario.robots[0].camera;
  EXPECT_EQ(16, yuv.at<cv::Vec3b>(static_cast<int>(cam.cy), static_cast<int>(cam.cx))[0]);  // straight down: own body
  EXPECT_EQ(16, yuv.at<cv::Vec3b>(0, 0)[0]);  // corner: outside the mirror's circle
  // Between them, the floor (not black).
  EXPECT_NE(16, yuv.at<cv::Vec3b>(static_cast<int>(cam.cy), static_cast<int>(cam.cx + 90))[0]);
}

TEST(OmniRenderer, FastRendererAgreesWithThePerPixelReference) {
  config::ScenarioConfig scenario = Scenario();
  config::ObstacleConfig disc;
  disc.type = config::ObstacleType::kDisc;
  disc.x = -1.0;
  disc.y = 0.8;
  disc.radius = 0.3;
  scenario.obstacles.push_back(disc);
  config::ObstacleConfig wall;
  wall.type = config::ObstacleType::kWall;
  wall.from = {-2.0, -1.5};
  wall.to = {2.5, -1.5};
  scenario.obstacles.push_back(wall);
  config::ObjectConfig box;
  box.x = 0.2;
  box.y = 1.3;
  scenario.objects.push_back(box);
  SimWorld world(scenario);
  OmniRenderer fast(scenario, {false, true, false});
  OmniRenderer reference(scenario, {false, true, true});
  for (int robot = 1; robot <= 2; ++robot) {
    cv::Mat a, b;
    fast.RenderYuv(robot, world, &a);
    reference.RenderYuv(robot, world, &b);
    cv::Mat diff;
    cv::absdiff(a.reshape(1), b.reshape(1), diff);
    EXPECT_EQ(0, cv::countNonZero(diff)) << "robot " << robot;
  }
}

TEST(OmniRenderer, FastRendererAgreesWithTheReferenceAcrossTheAzimuthSeam) {
  // The fast renderer tests each surface only on the pixels of its azimuth
  // and elevation range; straight behind the robot that range wraps round
  // (±π), and a surface very near spans a wide range. Polygons, a teammate
  // straight behind, a wall close by, three headings.
  for (const double heading : {0.0, 3.14159265358979323846, -2.0}) {
    SCOPED_TRACE(heading);
    config::ScenarioConfig scenario = Scenario();
    scenario.robots[0].start = {0.0, 0.0, heading};
    // Robot 2 straight behind robot 1 (azimuth ±π in robot 1's frame).
    scenario.robots[1].start = {-1.1 * std::cos(heading), -1.1 * std::sin(heading), 0.4};
    config::ObstacleConfig polygon;
    polygon.type = config::ObstacleType::kPolygon;
    const double bx = -2.0 * std::cos(heading), by = -2.0 * std::sin(heading);
    polygon.vertices = {{bx - 0.3, by - 0.2}, {bx + 0.3, by - 0.3}, {bx + 0.2, by + 0.3}, {bx - 0.25, by + 0.25}};
    polygon.height = 0.6;
    scenario.obstacles.push_back(polygon);
    config::ObstacleConfig wall;
    wall.type = config::ObstacleType::kWall;
    wall.from = {-3.0, 0.45};
    wall.to = {3.0, 0.45};
    scenario.obstacles.push_back(wall);
    SimWorld world(scenario);
    OmniRenderer fast(scenario, {false, true, false});
    OmniRenderer reference(scenario, {false, true, true});
    cv::Mat a, b;
    fast.RenderYuv(1, world, &a);
    reference.RenderYuv(1, world, &b);
    cv::Mat diff;
    cv::absdiff(a.reshape(1), b.reshape(1), diff);
    EXPECT_EQ(0, cv::countNonZero(diff));
    EXPECT_GT(CollarPixels(a).size(), 20u);  // the teammate behind is in view
  }
}

// Two-band collars (RobotConfig::collar_bands): robot 2 wears `bands`
// (upper, lower) instead of its single green collar; a third colour, blue,
// whose chroma no other surface has.
config::ScenarioConfig TwoBandScenario(const std::vector<std::string>& bands) {
  config::ScenarioConfig scenario = Scenario();
  config::ColorConfig blue;
  blue.name = "blue";
  blue.yuv = {90, 200, 110};
  scenario.colors.push_back(blue);
  scenario.robots[1].color = "";
  scenario.robots[1].collar_bands = bands;
  return scenario;
}

std::vector<cv::Point> PixelsOfChroma(const cv::Mat& yuv, int u, int v) {
  std::vector<cv::Point> pixels;
  for (int row = 0; row < yuv.rows; ++row) {
    for (int col = 0; col < yuv.cols; ++col) {
      const cv::Vec3b p = yuv.at<cv::Vec3b>(row, col);
      if (p[1] == u && p[2] == v) pixels.emplace_back(col, row);
    }
  }
  return pixels;
}

// Centroid of the pixels cv::omnidir::projectPoints puts robot 2's collar
// surface between heights z0 and z1 on, in robot 1's image (as
// CollarIsDrawnWhereCvOmnidirProjectsIt does for the whole band).
cv::Point2d ProjectedCollarCentroid(const config::ScenarioConfig& scenario, double z0, double z1) {
  const config::RobotConfig& me = scenario.robots[0];
  const config::RobotConfig& other = scenario.robots[1];
  const double c = std::cos(me.start.theta), s = std::sin(me.start.theta);
  const double bx = c * (other.start.x - me.start.x) + s * (other.start.y - me.start.y);
  const double by = -s * (other.start.x - me.start.x) + c * (other.start.y - me.start.y);
  std::vector<cv::Point3d> points;
  const double facing = std::atan2(-by, -bx);
  for (int i = 0; i <= 600; ++i) {
    const double a = facing - kPi / 2 + kPi * i / 600.0;
    const double x = bx + other.collar.radius * std::cos(a), y = by + other.collar.radius * std::sin(a);
    if (std::cos(a) * -x + std::sin(a) * -y <= 0) continue;
    for (int k = 0; k <= 30; ++k) {
      const double z = z0 + (z1 - z0) * k / 30.0;
      points.emplace_back(x, -y, -(z - me.camera.mount_height));
    }
  }
  const cv::Matx33d K(me.camera.fx, me.camera.skew, me.camera.cx, 0, me.camera.fy, me.camera.cy, 0, 0, 1);
  std::vector<cv::Point2d> projected;
  cv::omnidir::projectPoints(points, projected, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, me.camera.xi,
                             cv::Vec4d(0, 0, 0, 0));
  std::set<std::pair<int, int>> covered;
  for (const auto& p : projected) covered.insert({static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))});
  std::vector<cv::Point> pixels;
  for (const auto& [u, v] : covered) pixels.emplace_back(u, v);
  return Centroid(pixels);
}

TEST(OmniRenderer, TwoBandCollarIsTheSingleCollarSplitAtItsHeight) {
  const config::ScenarioConfig single = Scenario();  // robot 2: green (U 60, V 60)
  const config::ScenarioConfig banded = TwoBandScenario({"blue", "green"});
  SimWorld world(single);
  cv::Mat one, two;
  OmniRenderer(single, {false, true, false}).RenderYuv(1, world, &one);
  OmniRenderer(banded, {false, true, false}).RenderYuv(1, world, &two);
  const std::vector<cv::Point> whole = PixelsOfChroma(one, 60, 60);
  const std::vector<cv::Point> upper = PixelsOfChroma(two, 200, 110);
  const std::vector<cv::Point> lower = PixelsOfChroma(two, 60, 60);
  ASSERT_GT(upper.size(), 10u);
  ASSERT_GT(lower.size(), 10u);
  // The same pixels as the single collar, each in one band.
  std::set<std::pair<int, int>> bands;
  for (const auto& p : upper) bands.insert({p.x, p.y});
  for (const auto& p : lower) EXPECT_TRUE(bands.insert({p.x, p.y}).second) << p << " in both bands";
  std::set<std::pair<int, int>> collar;
  for (const auto& p : whole) collar.insert({p.x, p.y});
  EXPECT_EQ(bands, collar);
  // Everything else unchanged, to the byte (the luma of the collar's pixels
  // is the shaded paint of each band's colour).
  cv::Mat mask(one.size(), CV_8UC1, cv::Scalar(255));
  for (const auto& p : whole) mask.at<uint8_t>(p) = 0;
  cv::Mat diff;
  cv::absdiff(one.reshape(1), two.reshape(1), diff);
  cv::Mat diff_pixels = diff.reshape(3);
  std::vector<cv::Mat> channels;
  cv::split(diff_pixels, channels);
  for (const cv::Mat& channel : channels) {
    cv::Mat outside;
    channel.copyTo(outside, mask);
    EXPECT_EQ(0, cv::countNonZero(outside));
  }
  // Each band where cv::omnidir projects it: the upper band, the higher
  // one, is the outer one in the image (farther from the principal point).
  const config::RobotConfig& other = banded.robots[1];
  const double h = other.collar.height, half = other.collar.band_height / 2;
  const cv::Point2d drawn_upper = Centroid(upper), drawn_lower = Centroid(lower);
  const cv::Point2d projected_upper = ProjectedCollarCentroid(banded, h, h + half);
  const cv::Point2d projected_lower = ProjectedCollarCentroid(banded, h - half, h);
  EXPECT_LT(cv::norm(drawn_upper - projected_upper), 1.0) << drawn_upper << " vs " << projected_upper;
  EXPECT_LT(cv::norm(drawn_lower - projected_lower), 1.0) << drawn_lower << " vs " << projected_lower;
  const cv::Point2d centre(banded.robots[0].camera.cx, banded.robots[0].camera.cy);
  EXPECT_GT(cv::norm(drawn_upper - centre), cv::norm(drawn_lower - centre) + 2.0);
}

TEST(OmniRenderer, TwoBandCollarsFastRendererAgreesWithTheReference) {
  for (const auto& bands : {std::vector<std::string>{"blue", "green"}, std::vector<std::string>{"green", "blue"}}) {
    config::ScenarioConfig scenario = TwoBandScenario(bands);
    config::ObstacleConfig box;  // hides part of robot 2's collar from robot 1
    box.type = config::ObstacleType::kBox;
    box.x = 0.75;
    box.y = 0.22;
    box.length = 0.15;
    box.width = 0.15;
    box.height = 0.5;
    scenario.obstacles.push_back(box);
    SimWorld world(scenario);
    for (int robot = 1; robot <= 2; ++robot) {
      cv::Mat a, b;
      OmniRenderer(scenario, {false, true, false}).RenderYuv(robot, world, &a);
      OmniRenderer(scenario, {false, true, true}).RenderYuv(robot, world, &b);
      cv::Mat diff;
      cv::absdiff(a.reshape(1), b.reshape(1), diff);
      EXPECT_EQ(0, cv::countNonZero(diff)) << "robot " << robot;
      if (robot == 1) {
        EXPECT_GT(PixelsOfChroma(a, 200, 110).size(), 10u);  // still partly in view
      }
    }
  }
}

TEST(OmniRenderer, SameTickSameBytesAndYuyvLayout) {
  const config::ScenarioConfig scenario = Scenario();
  SimWorld world(scenario);
  OmniRenderer a(scenario), b(scenario);
  omniform_msgs::frame_t fa{}, fb{}, fc{};
  a.Render(1, world, 7, &fa);
  b.Render(1, world, 7, &fb);
  a.Render(1, world, 8, &fc);
  EXPECT_EQ(+omniform_msgs::frame_t::FORMAT_YUYV, fa.format);  // + : lcm-gen declares, never defines, its constants
  EXPECT_EQ(640 * 480 * 2, fa.size);
  EXPECT_EQ(fa.data, fb.data);
  EXPECT_NE(fa.data, fc.data);  // another tick: other noise
  OmniRenderer bgr(scenario, {true, false, false});
  omniform_msgs::frame_t fd{};
  bgr.Render(1, world, 7, &fd);
  EXPECT_EQ(+omniform_msgs::frame_t::FORMAT_BGR, fd.format);
  EXPECT_EQ(640 * 480 * 3, fd.size);
}

TEST(OmniRenderer, CorruptedFractionIsTheConfiguredOne) {
  config::ScenarioConfig scenario = Scenario();
  scenario.sensing.corruption_fraction = 0.175;
  SimWorld world(scenario);
  OmniRenderer renderer(scenario);
  std::map<Corruption, int> kinds;
  constexpr int kFrames = 1000;
  int corrupted = 0;
  for (int tick = 0; tick < kFrames; ++tick) {
    const Corruption kind = renderer.CorruptionOf(1 + tick % 2, tick);
    corrupted += kind != Corruption::kNone;
    ++kinds[kind];
  }
  // Binomial: σ = sqrt(0.175 · 0.825 / 1000) = 1.2 points; the issue allows 2.
  EXPECT_NEAR(0.175, static_cast<double>(corrupted) / kFrames, 0.02);
  // Each kind occurs, and the frames Render gives for it are what it says:
  // dropped frames are empty, the others differ from the clean image in
  // far more than noise (mean |ΔY| of the noisy clean frame is ~1.6).
  OmniRenderer clean(scenario, {false, true, false});
  for (Corruption kind : {Corruption::kTearing, Corruption::kSnow, Corruption::kColorBleeding, Corruption::kLostSync,
                          Corruption::kDropped}) {
    EXPECT_GT(kinds[kind], 10) << ToString(kind);
    int tick = 0;
    while (renderer.CorruptionOf(1, tick) != kind) ++tick;
    omniform_msgs::frame_t frame{}, reference{};
    EXPECT_EQ(kind, renderer.Render(1, world, tick, &frame).corruption);
    clean.Render(1, world, tick, &reference);
    if (kind == Corruption::kDropped) {
      EXPECT_EQ(0, frame.size);
      continue;
    }
    ASSERT_EQ(reference.size, frame.size);
    double difference = 0;
    for (size_t i = 0; i < frame.data.size(); ++i) difference += std::abs(frame.data[i] - reference.data[i]);
    EXPECT_GT(difference / static_cast<double>(frame.data.size()), 3.0) << ToString(kind);
  }
}

}  // namespace
}  // namespace omniform::sim
