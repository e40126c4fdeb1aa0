// The perception on JPEG frames — what R<i>.IMAGE carries over udpm:// and
// from a real camera (formation_sim --frames jpeg, formation_bridge): the
// renderer's frame converted to BGR, cv::imencode ".jpg" at quality 90 (8×8
// blocks, 4:2:0 chroma: ringing at the own-body mask and at every edge,
// the collars' chroma smeared over 16×16 px), decoded by FrameDecoder as a
// FORMAT_JPEG frame. The bounds are the raw frames' wherever JPEG leaves
// them reachable; where it does not the tolerance is argued at the test.
#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <string>

#include "omniform/vision/corrupt_frame_detector.h"
#include "omniform/vision/frame_decoder.h"
#include "omniform/vision/frame_perception.h"
#include "omniform/vision/obstacle_detector.h"
#include "omniform/vision/teammate_detector.h"
#include "vision/rendered_scene_util.h"

namespace omniform::vision {
namespace {

using testing::Box;
using testing::BoxCorners;
using testing::NearestOnPolygon;
using testing::Scenario;
using testing::ToBody;

constexpr double kPi = 3.14159265358979323846;

// As formation_sim's EncodeJpeg: YUYV -> BGR (OpenCV's BT.601) -> JPEG.
omniform_msgs::frame_t ToJpeg(const omniform_msgs::frame_t& yuyv, int quality = 90) {
  omniform_msgs::frame_t jpeg = yuyv;
  const cv::Mat packed(yuyv.height, yuyv.width, CV_8UC2, const_cast<std::uint8_t*>(yuyv.data.data()));
  cv::Mat bgr;
  cv::cvtColor(packed, bgr, cv::COLOR_YUV2BGR_YUYV);
  cv::imencode(".jpg", bgr, jpeg.data, {cv::IMWRITE_JPEG_QUALITY, quality});
  jpeg.size = static_cast<int32_t>(jpeg.data.size());
  jpeg.format = omniform_msgs::frame_t::FORMAT_JPEG;
  return jpeg;
}

// One robot's perception of one frame, as the robot node runs it
// (FramePerception's steps, then the obstacle detector with the teammates seen).
struct Perceived {
  bool rejected = false;
  std::vector<Detection> teammates;
  ObstacleReading obstacle;
};

class Perception {
 public:
  Perception(const config::ScenarioConfig& scenario, int robot)
      : decoder_(640, 480),
        corrupt_(scenario.RobotOrThrow(robot).camera),
        teammates_(scenario.RobotOrThrow(robot).camera, scenario.colors, TeammatesOf(scenario, robot)),
        obstacles_(scenario.RobotOrThrow(robot), ObstacleDetectorParamsFromConfig(scenario.vision)) {}

  Perceived Run(const omniform_msgs::frame_t& frame) {
    Perceived out;
    ImageView view;
    EXPECT_EQ(decoder_.Decode(frame, &view), FrameStatus::kOk);
    out.rejected = corrupt_.Check(view).rejected();
    EXPECT_EQ(teammates_.Detect(view, &out.teammates), ImageStatus::kOk);
    std::vector<Eigen::Vector2d> axes;
    for (const Detection& d : out.teammates) axes.emplace_back(d.range * std::cos(d.bearing), d.range * std::sin(d.bearing));
    EXPECT_EQ(obstacles_.Detect(view, axes, &out.obstacle), FrameStatus::kOk);
    return out;
  }
  const ObstacleDetector& Obstacles() const { return obstacles_; }

 private:
  FrameDecoder decoder_;
  CorruptFrameDetector corrupt_;
  TeammateDetector teammates_;
  ObstacleDetector obstacles_;
};

config::ScenarioConfig PaperScenario() {
  return config::LoadScenarioConfig(std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml");
}

// The paper scenario's triangle with the leader at `leader` (world frame),
// the followers at their shape offsets in the leader's frame.
std::vector<config::Pose2> TrianglePoses(const config::ScenarioConfig& scenario, const config::Pose2& leader) {
  std::vector<config::Pose2> poses;
  const double c = std::cos(leader.theta), s = std::sin(leader.theta);
  for (const config::RobotConfig& robot : scenario.robots) {
    const Eigen::Vector2d offset = robot.start.x == 0.0 && robot.start.y == 0.0
                                       ? Eigen::Vector2d::Zero()
                                       : Eigen::Vector2d(robot.start.x, robot.start.y);
    poses.push_back({leader.x + c * offset.x() - s * offset.y(), leader.y + s * offset.x() + c * offset.y(), leader.theta});
  }
  return poses;
}

// The issue's scene: the paper scenario's start and a few poses of the
// triangle along the leader's path (its sinusoid: amplitude 0.5 m,
// wavelength 6 m, from x = 1.5 m), each follower a little off its place and
// heading, every robot's frame JPEG-encoded, noise on, corruption off. No
// static obstacle is within 1.5 m of any robot in these poses, so every
// obstacle reported within δ_safe (switching.delta_safe_m, 0.8 m) is false,
// and so is every collision flag.
TEST(JpegFrames, NoFalseObstacleWithinDeltaSafeNorCollisionOnThePaperScenario) {
  config::ScenarioConfig scenario = PaperScenario();
  scenario.sensing.corruption_fraction = 0.0;
  const double delta_safe = scenario.switching.delta_safe;
  ASSERT_GT(delta_safe, 0.5);
  sim::OmniRenderer renderer(scenario);
  std::map<int, Perception> perception;
  for (int robot = 1; robot <= 3; ++robot) perception.emplace(robot, Perception(scenario, robot));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-1.0, 1.0);
  int frames = 0, false_obstacles = 0, collisions = 0, teammates_seen = 0;
  double least = 1e9;
  for (int pose = 0; pose < 8; ++pose) {
    const double x = 0.55 * pose;
    const double y = x > 1.5 ? 0.5 * std::sin(2 * kPi * (x - 1.5) / 6.0) : 0.0;
    const double heading = x > 1.5 ? std::atan(0.5 * 2 * kPi / 6.0 * std::cos(2 * kPi * (x - 1.5) / 6.0)) : 0.0;
    std::vector<config::Pose2> poses = TrianglePoses(scenario, {x, y, heading});
    if (pose > 0) {
      for (std::size_t i = 1; i < poses.size(); ++i) {
        poses[i].x += 0.08 * jitter(rng);
        poses[i].y += 0.08 * jitter(rng);
        poses[i].theta += 0.25 * jitter(rng);
      }
    }
    config::ScenarioConfig placed = scenario;
    for (std::size_t i = 0; i < poses.size(); ++i) placed.robots[i].start = poses[i];
    sim::SimWorld world(placed);
    for (int robot = 1; robot <= 3; ++robot) {
      omniform_msgs::frame_t frame;
      renderer.Render(robot, world, pose * 3 + robot, &frame);
      const Perceived seen = perception.at(robot).Run(ToJpeg(frame));
      ++frames;
      EXPECT_FALSE(seen.rejected) << "pose " << pose << " R" << robot;
      teammates_seen += static_cast<int>(seen.teammates.size());
      const bool near = seen.obstacle.valid && seen.obstacle.distance < delta_safe;
      false_obstacles += near;
      collisions += seen.obstacle.collision;
      if (seen.obstacle.valid) least = std::min(least, seen.obstacle.distance);
      EXPECT_FALSE(near) << "pose " << pose << " R" << robot << ": obstacle at " << seen.obstacle.distance << " m, "
                         << seen.obstacle.direction << " rad";
      EXPECT_FALSE(seen.obstacle.collision) << "pose " << pose << " R" << robot;
    }
  }
  EXPECT_EQ(teammates_seen, 2 * frames) << "every robot sees both teammates";
  std::printf("[ figures  ] JPEG paper scenario: %d frames, %d obstacles within delta_safe %.2f m, %d collisions, "
              "nearest reading %.3f m\n",
              frames, false_obstacles, delta_safe, collisions, least);
}

using testing::Tally;

// The raw frames' bounds (corrupt_frame_detector_test) on JPEG frames: >= 95 %
// of the corrupted frames of every kind rejected, <= 2 % of the clean ones,
// each on >= 200 frames; the same scenes (three robots driving circles, an
// obstacle in view, corruption_fraction 0.5).
TEST(JpegFrames, CorruptedFramesAreRejectedAndCleanOnesKept) {
  const CorruptFrameDetector detector(Scenario({{0.0, 0.0, 0.0}}).robots[0].camera);
  FrameDecoder decoder(640, 480);
  testing::RejectionTallies tallies;
  const bool enough = testing::DriveCorruptFrameScenes(
      [&](int, const omniform_msgs::frame_t& frame, sim::Corruption kind) {
        if (kind == sim::Corruption::kDropped) return;
        ImageView view;
        const FrameStatus status = decoder.Decode(ToJpeg(frame), &view);
        EXPECT_EQ(status, FrameStatus::kOk);
        if (status == FrameStatus::kOk) tallies.Add(kind, detector.Check(view).rejected());
      },
      [&] { return tallies.Enough(200); });
  ASSERT_TRUE(enough) << "not enough frames of each kind";
  const Tally& clean = tallies.clean;
  const Tally& corrupted = tallies.corrupted;
  const auto& by_kind = tallies.by_kind;
  EXPECT_GE(corrupted.rate(), 0.95);
  EXPECT_LE(clean.rate(), 0.02);
  std::printf("[ figures  ] JPEG: corrupted rejected %d/%d (%.1f %%), clean rejected %d/%d (%.1f %%)\n",
              corrupted.rejected, corrupted.frames, 100 * corrupted.rate(), clean.rejected, clean.frames,
              100 * clean.rate());
  for (const auto& [kind, tally] : by_kind) {
    std::printf("[ figures  ]   %-15s %d/%d rejected\n", sim::ToString(kind).c_str(), tally.rejected, tally.frames);
    if (kind != sim::Corruption::kNone) {
      EXPECT_GE(tally.rate(), 0.95) << sim::ToString(kind);
    }
  }
}

// The raw frames' bound (obstacle_detector_test) on JPEG frames: obstacle
// distance within 5 cm of the truth for a box within 1 m, the same 24
// placements (0.5-1.0 m from one of three faces, eight headings). A real
// obstacle's side is still no floor after JPEG, and its contact is where the
// floor ends: the ringing blurs that edge by a pixel or two (2.4 cm each at
// 1 m), inside the bound.
TEST(JpegFrames, ObstacleDistanceWithinFiveCentimetresWithinOneMetre) {
  config::ScenarioConfig scenario = Scenario({{0.0, 0.0, 0.0}});
  scenario.obstacles.push_back(Box(0.0, 0.0, 0.0, 0.4, 0.8));
  scenario.sensing.corruption_fraction = 0.0;
  sim::OmniRenderer renderer(scenario);
  ObstacleDetector detector(scenario.robots[0]);
  FrameDecoder decoder(640, 480);
  double worst = 0.0, sum_squared = 0.0, worst_point = 0.0;
  int count = 0, collisions = 0;
  for (int k = 0; k < 24; ++k) {
    const double distance = 0.5 + 0.5 * ((k * 5) % 8) / 7.0;
    const double along = 0.25 * std::sin(1.7 * k);
    config::Pose2 pose{-0.2 - distance, along, 0.0};
    if (k % 3 == 1) pose = {along * 0.6, 0.4 + distance, 0.0};
    if (k % 3 == 2) pose = {0.2 + distance, -along, 0.0};
    pose.theta = k * kPi / 4 + 0.1;
    config::ScenarioConfig placed = scenario;
    placed.robots[0].start = pose;
    sim::SimWorld world(placed);
    omniform_msgs::frame_t frame;
    renderer.Render(1, world, k, &frame);
    ImageView view;
    ASSERT_EQ(decoder.Decode(ToJpeg(frame), &view), FrameStatus::kOk);
    ObstacleReading reading;
    ASSERT_EQ(detector.Detect(view, {}, &reading), FrameStatus::kOk);
    const Eigen::Vector2d truth = ToBody(pose, NearestOnPolygon({pose.x, pose.y}, BoxCorners(scenario.obstacles[0])));
    ASSERT_TRUE(reading.valid) << "placement " << k;
    const double error = reading.distance - truth.norm();
    EXPECT_LE(std::abs(error), 0.05) << "box at " << truth.norm() << " m, bearing " << std::atan2(truth.y(), truth.x());
    // The point itself: where the face is nearly perpendicular to the ray it
    // may slide along it as far as the 5 cm allow, sqrt(2 * 1 m * 5 cm) =
    // 0.32 m (JPEG's blur at the base makes it slide farther than on raw
    // frames, where it stays within 0.12 m).
    EXPECT_LE((reading.nearest - truth).norm(), 0.32) << "placement " << k;
    worst_point = std::max(worst_point, (reading.nearest - truth).norm());
    collisions += reading.collision;
    worst = std::max(worst, std::abs(error));
    sum_squared += error * error;
    ++count;
  }
  EXPECT_EQ(collisions, 0) << "every face is >= 0.25 m off the footprint";
  std::printf("[ figures  ] JPEG obstacle distance: %d placements at 0.5-1.0 m, RMS error %.4f m, worst %.4f m, "
              "nearest point worst %.3f m off\n",
              count, std::sqrt(sum_squared / count), worst, worst_point);
}

// The collision rule on a JPEG frame: a face 3 cm off the front bumper is a
// collision, one 20 cm off is not (the raw test's two cases).
TEST(JpegFrames, CollisionFlagOnlyWhenAnObstacleTouchesTheFootprint) {
  for (const auto& [face, collision] : {std::pair{0.28, true}, {0.45, false}}) {
    config::ScenarioConfig scenario = Scenario({{0.0, 0.0, 0.0}});
    scenario.sensing.corruption_fraction = 0.0;
    scenario.obstacles.push_back(Box(face + 0.2, 0.0, 0.0, 0.4, 1.0));
    sim::SimWorld world(scenario);
    sim::OmniRenderer renderer(scenario);
    omniform_msgs::frame_t frame;
    renderer.Render(1, world, 1, &frame);
    FrameDecoder decoder(640, 480);
    ImageView view;
    ASSERT_EQ(decoder.Decode(ToJpeg(frame), &view), FrameStatus::kOk);
    ObstacleDetector detector(scenario.robots[0]);
    ObstacleReading reading;
    ASSERT_EQ(detector.Detect(view, {}, &reading), FrameStatus::kOk);
    ASSERT_TRUE(reading.valid);
    EXPECT_EQ(reading.collision, collision) << "face at " << face;
    EXPECT_LE(reading.distance, face + 0.05);
  }
}

// Collar bearing and range on JPEG frames, as rendered_teammates_test on raw
// ones (robot 1 sees seven teammates at 0.6-2.0 m, 12 scenes) but with the
// renderer's noise on, as the simulator sends them. Raw frames give 0.06°
// and 0.4 % RMS. JPEG moves a collar's edge pixels in and out of its box
// (4:2:0 chroma, ringing), a perimeter effect on the centroid: the issue's
// bounds, 0.5° and 3 % RMS, hold for the six colours whose paint survives
// the BGR conversion. Yellow (U 58) does not: on its shaded side (Y ≈ 80)
// the BGR conversion needs B ≈ −66 and clips it to 0, so that side comes
// back with U ≈ 87-100, outside its box even widened (86): the blob is the
// lit half, and its centroid moves toward it by ≈ 4/(3π) of the collar's
// angular half-width asin(r/ρ) (2.3° at 1 m). Bound for yellow: within that
// half-width, range within 3 %, seen in >= 10 of the 12 scenes. (The
// scenario palettes' red, green and blue are all in the first group.)
TEST(JpegFrames, CollarBearingAndRangeOnJpegFrames) {
  std::mt19937 rng(7);
  config::ScenarioConfig scenario = Scenario(std::vector<config::Pose2>(8));
  scenario.sensing.corruption_fraction = 0.0;
  sim::OmniRenderer renderer(scenario);
  TeammateDetector detector(scenario.robots[0].camera, scenario.colors, TeammatesOf(scenario, 1));
  FrameDecoder decoder(640, 480);
  const int yellow = 4;  // robot 4 wears the palette's fourth colour
  ASSERT_EQ(scenario.robots[yellow - 1].color, "yellow");
  const double collar_radius = scenario.robots[0].collar.radius;
  double bearing_squared = 0.0, range_squared = 0.0, worst_bearing = 0.0, worst_range = 0.0;
  double yellow_worst_bearing = 0.0, yellow_worst_range = 0.0;
  int detections = 0, expected = 0, yellow_seen = 0;
  for (int scene = 0; scene < 12; ++scene) {
    const std::vector<config::Pose2> poses = testing::RingOfSevenTeammates(rng);
    const config::Pose2& me = poses[0];
    config::ScenarioConfig placed = scenario;
    for (std::size_t i = 0; i < poses.size(); ++i) placed.robots[i].start = poses[i];
    sim::SimWorld world(placed);
    omniform_msgs::frame_t frame;
    renderer.Render(1, world, scene, &frame);
    ImageView view;
    ASSERT_EQ(decoder.Decode(ToJpeg(frame), &view), FrameStatus::kOk);
    std::vector<Detection> found;
    ASSERT_EQ(detector.Detect(view, &found), ImageStatus::kOk);
    expected += 6;
    for (const Detection& d : found) {
      const config::Pose2& other = poses[static_cast<std::size_t>(d.teammate - 1)];
      const Eigen::Vector2d truth = ToBody(me, {other.x, other.y});
      const double bearing_error = std::abs(std::remainder(d.bearing - std::atan2(truth.y(), truth.x()), 2 * kPi));
      const double range_error = std::abs(d.range - truth.norm()) / truth.norm();
      if (d.teammate == yellow) {
        ++yellow_seen;
        EXPECT_LE(bearing_error, std::asin(collar_radius / truth.norm())) << "scene " << scene;
        EXPECT_LE(range_error, 0.03) << "scene " << scene;
        yellow_worst_bearing = std::max(yellow_worst_bearing, bearing_error);
        yellow_worst_range = std::max(yellow_worst_range, range_error);
        continue;
      }
      bearing_squared += bearing_error * bearing_error;
      range_squared += range_error * range_error;
      worst_bearing = std::max(worst_bearing, bearing_error);
      worst_range = std::max(worst_range, range_error);
      ++detections;
    }
  }
  EXPECT_EQ(detections, expected) << "every in-gamut teammate within 2 m seen";
  EXPECT_GE(yellow_seen, 10);
  const double bearing_rms_deg = std::sqrt(bearing_squared / std::max(1, detections)) * 180 / kPi;
  const double range_rms_pct = 100 * std::sqrt(range_squared / std::max(1, detections));
  EXPECT_LE(bearing_rms_deg, 0.5);
  EXPECT_LE(range_rms_pct, 3.0);
  std::printf("[ figures  ] JPEG collars (6 colours): bearing %.3f deg RMS (worst %.3f), range %.2f %% RMS (worst "
              "%.2f %%), %d/%d teammates\n",
              bearing_rms_deg, worst_bearing * 180 / kPi, range_rms_pct, 100 * worst_range, detections, expected);
  std::printf("[ figures  ] JPEG collars (yellow): seen %d/12, worst bearing %.3f deg, worst range %.2f %%\n",
              yellow_seen, yellow_worst_bearing * 180 / kPi, 100 * yellow_worst_range);
}

}  // namespace
}  // namespace omniform::vision
