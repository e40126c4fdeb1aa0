// Two-band collars (RobotConfig::collar_bands; DESIGN.md "Vision") on frames
// the simulator's renderer draws: each robot's identity is the ordered pair
// (upper band, lower band), decoded by TeammateDetector, with bearing and
// range measured as for a single collar and held to the same bounds as
// RenderedTeammates.BearingAndRangeAgreeWithTheRenderersGeometry (clean
// frames, teammates 0.6-2.0 m away: bearing <= 0.5 deg RMS, range <= 3 % RMS).
#include "omniform/vision/teammate_detector.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "omniform/vision/frame_decoder.h"
#include "omniform/vision/frame_perception.h"
#include "vision/rendered_scene_util.h"

namespace omniform::vision {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;
// A detection farther than this from its robot's truth is a misidentification
// (another robot's collar, or bands of two robots paired): ten times the
// bearing bound, and a third of the closest the test scenes put two robots
// apart on one bearing.
constexpr double kMisidentifiedBearing = 5.0 * kPi / 180.0;  // [rad]
constexpr double kMisidentifiedRange = 0.15;                 // relative

using Bands = std::vector<std::string>;  // {upper, lower}; one entry: a single collar

// Robot i + 1 wears collars[i]; robot 1 (the observer) wears a single azure
// collar unless collars says otherwise. Default palette, the renderer's
// default noise.
config::ScenarioConfig Team(const std::vector<Bands>& collars, const std::vector<config::Pose2>& poses) {
  config::ScenarioConfig scenario = testing::Scenario(poses);
  for (std::size_t i = 0; i < scenario.robots.size(); ++i) {
    config::RobotConfig& robot = scenario.robots[i];
    const Bands& collar = collars.at(i);
    robot.color = collar.size() == 1 ? collar[0] : "";
    robot.collar_bands = collar.size() == 2 ? collar : Bands{};
  }
  return scenario;  // the collars are checked by TeammateDetector's constructor
}

struct Truth {
  double bearing = 0.0, range = 0.0;  // [rad], [m] in robot 1's body frame
};

Truth TruthOf(const config::ScenarioConfig& scenario, int robot) {
  const config::Pose2& me = scenario.robots[0].start;
  const config::Pose2& other = scenario.robots.at(static_cast<std::size_t>(robot - 1)).start;
  const Eigen::Vector2d body = testing::ToBody(me, {other.x, other.y});
  return {std::atan2(body.y(), body.x()), body.norm()};
}

config::ScenarioConfig Uncorrupted(config::ScenarioConfig scenario) {
  scenario.sensing.corruption_fraction = 0.0;
  return scenario;
}

// Robot 1's eye on a team and its obstacles: renderers (clean, and with the
// configured noise and brightness changes, never corrupted) and detector
// built once, for scenes that differ only in the robots' poses.
class Observer {
 public:
  explicit Observer(const config::ScenarioConfig& scenario)
      : scenario_(Uncorrupted(scenario)),
        clean_(scenario_, {false, true, false}),
        noisy_(scenario_),
        detector_(scenario_.robots[0].camera, scenario_.colors, TeammatesOf(scenario_, 1)) {}

  /// Robot 1's detections in the frame of `placed` (the team's scenario
  /// with the scene's poses).
  std::vector<Detection> Detect(const config::ScenarioConfig& placed, bool clean, int64_t tick = 0) {
    sim::SimWorld world(placed);
    omniform_msgs::frame_t frame;
    (clean ? clean_ : noisy_).Render(1, world, tick, &frame);
    std::vector<Detection> found;
    EXPECT_EQ(detector_.Detect(testing::View(frame), &found), ImageStatus::kOk);
    return found;
  }
  const TeammateDetector& detector() const { return detector_; }

 private:
  config::ScenarioConfig scenario_;
  sim::OmniRenderer clean_, noisy_;
  TeammateDetector detector_;
};

std::vector<Detection> Detect(const config::ScenarioConfig& scenario, bool clean, int64_t tick = 0) {
  return Observer(scenario).Detect(scenario, clean, tick);
}

config::ScenarioConfig Placed(config::ScenarioConfig scenario, const std::vector<config::Pose2>& poses) {
  for (std::size_t i = 0; i < poses.size(); ++i) scenario.robots.at(i).start = poses[i];
  return scenario;
}

// Errors of the detections of one or more scenes against the truth.
struct Tally {
  double bearing_squared = 0.0, range_squared = 0.0;
  int detected = 0, expected = 0, misidentified = 0, duplicated = 0;
  void Add(const config::ScenarioConfig& scenario, const std::vector<Detection>& found,
           const std::vector<int>& visible) {
    expected += static_cast<int>(visible.size());
    std::map<int, int> count;
    for (const Detection& d : found) {
      if (++count[d.teammate] > 1) ++duplicated;
      const Truth truth = TruthOf(scenario, d.teammate);
      const double bearing_error = std::remainder(d.bearing - truth.bearing, 2 * kPi);
      const double range_error = (d.range - truth.range) / truth.range;
      const bool expected_here = std::find(visible.begin(), visible.end(), d.teammate) != visible.end();
      if (!expected_here || std::abs(bearing_error) > kMisidentifiedBearing ||
          std::abs(range_error) > kMisidentifiedRange) {
        ++misidentified;
        ADD_FAILURE() << scenario.name << ": robot " << d.teammate << " reported at bearing "
                      << d.bearing * 180 / kPi << " deg, range " << d.range << " m; truth "
                      << truth.bearing * 180 / kPi << " deg, " << truth.range << " m";
        continue;
      }
      bearing_squared += bearing_error * bearing_error;
      range_squared += range_error * range_error;
      ++detected;
    }
  }
  double BearingRmsDeg() const { return detected > 0 ? std::sqrt(bearing_squared / detected) * 180 / kPi : 0.0; }
  double RangeRmsPct() const { return detected > 0 ? 100 * std::sqrt(range_squared / detected) : 0.0; }
};

std::vector<int> Teammates(std::size_t robots) {
  std::vector<int> ids;
  for (int id = 2; id <= static_cast<int>(robots); ++id) ids.push_back(id);
  return ids;
}

// Seven two-band teammates, among them the swapped pairs [red, green] /
// [green, red] and [blue, yellow] / [yellow, blue], and [red, blue], whose
// bands' chroma mixed at their boundary (4:2:2 pairs) is violet's.
const std::vector<Bands> kSevenTwoBand = {{"azure"},          {"red", "green"},   {"green", "red"},
                                          {"blue", "yellow"}, {"yellow", "blue"}, {"red", "blue"},
                                          {"violet", "orange"}, {"orange", "teal"}};

// The same positions as RenderedTeammates' accuracy test (RingOfSevenTeammates
// from seed 7, 12 scenes: 0.6-2.0 m, bearings about 51 deg apart), two-band
// collars on every teammate; clean frames and noisy ones.
TEST(TwoBandCollars, IdentityBearingAndRangeWithinTheSingleCollarBounds) {
  const config::ScenarioConfig team = Team(kSevenTwoBand, std::vector<config::Pose2>(8));
  Observer observer(team);
  for (const bool clean : {true, false}) {
    SCOPED_TRACE(clean ? "clean" : "noisy");
    std::mt19937 rng(7);
    Tally tally;
    for (int scene = 0; scene < 12; ++scene) {
      const config::ScenarioConfig scenario = Placed(team, testing::RingOfSevenTeammates(rng));
      tally.Add(scenario, observer.Detect(scenario, clean, scene), Teammates(8));
    }
    EXPECT_EQ(tally.misidentified, 0);
    EXPECT_EQ(tally.duplicated, 0);
    EXPECT_EQ(tally.detected, tally.expected) << "every two-band teammate within 2 m seen";
    EXPECT_LE(tally.BearingRmsDeg(), 0.5);
    EXPECT_LE(tally.RangeRmsPct(), 3.0);
    std::printf("[ figures  ] two-band, %s: bearing %.3f deg RMS, range %.2f %% RMS, %d/%d teammates\n",
                clean ? "clean" : "noisy", tally.BearingRmsDeg(), tally.RangeRmsPct(), tally.detected, tally.expected);
  }
}

// [red, green] and [green, red] side by side, one behind the other on
// nearly one bearing (both collars in view: the farther one's appears
// outside the nearer one's), and at the far end of the range.
TEST(TwoBandCollars, SwappedBandsAreTwoIdentities) {
  const std::vector<Bands> collars = {{"azure"}, {"red", "green"}, {"green", "red"}};
  struct Case {
    const char* name;
    config::Pose2 two, three;
  };
  const Case cases[] = {
      {"side by side", {1.2, 0.25, 0.0}, {1.2, -0.25, 0.5}},
      {"one behind the other", {0.9, 0.05, 1.6}, {1.7, -0.05, 0.0}},
      {"the other behind the one", {1.7, 0.05, 0.0}, {0.9, -0.05, 1.6}},
      {"far, left and right", {0.3, 1.9, 0.0}, {-0.4, -1.95, 2.0}},
      {"behind the observer", {-0.8, 0.3, 0.0}, {-1.5, -0.9, 1.0}},
  };
  Observer observer(Team(collars, std::vector<config::Pose2>(3)));
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    config::ScenarioConfig scenario = Team(collars, {{0.0, 0.0, 0.0}, c.two, c.three});
    scenario.name = c.name;
    for (const bool clean : {true, false}) {
      Tally tally;
      tally.Add(scenario, observer.Detect(scenario, clean), {2, 3});
      EXPECT_EQ(tally.detected, 2) << (clean ? "clean" : "noisy");
      EXPECT_EQ(tally.misidentified, 0);
      EXPECT_LE(tally.BearingRmsDeg(), 0.5);
      EXPECT_LE(tally.RangeRmsPct(), 3.0);
    }
  }
}

// Occlusion: a tall post hides part of robot 2's collar's width; a box as
// high as the line of sight to robot 3's collar's centre hides its lower
// band whole, leaving its upper band in view. Robot 2 is still seen, where a
// single collar at its place is seen (the same errors within 0.2 deg and
// 1 %); robot 3 is not reported, and neither band's blob passes for anyone
// else.
TEST(TwoBandCollars, PartlyOccludedCollarsAreReadOrLeftOutNeverMisread) {
  const config::Pose2 me{0.0, 0.0, 0.0}, two{1.4, 0.4, 0.3}, three{-1.2, 0.9, 0.0};
  const std::vector<Bands> collars = {{"azure"}, {"red", "green"}, {"green", "red"}, {"teal"}};
  config::ScenarioConfig scenario = Team(collars, {me, two, three, {0.2, -1.5, 0.0}});
  scenario.name = "occluded";
  // The post: 0.6 m tall, its edge at the collar's axis's bearing, so that
  // it hides about a third of the collar's visible width.
  const double bearing_two = std::atan2(two.y, two.x), at = 0.75;
  const double side = 0.10;
  const double offset = 0.5 * side + 0.02;  // from the line of sight to the post's centre, across it
  scenario.obstacles.push_back(testing::Box(at * std::cos(bearing_two) + offset * std::sin(bearing_two),
                                            at * std::sin(bearing_two) - offset * std::cos(bearing_two),
                                            bearing_two, side, side, 0.6));
  // The box before robot 3: its far top edge at range d_far on the line of
  // sight; the ray over it reaches height h − (h − top) ρ / d_far at the
  // collar's range ρ: chosen to be 0.205 m, just above the band boundary.
  const config::RobotConfig& wearer = scenario.robots[2];
  const double rho = std::hypot(three.x, three.y), depth = 0.2, d_far = rho - 0.3;
  const double h = wearer.camera.mount_height;
  const double top = h - (h - (wearer.collar.height + 0.005)) * d_far / rho;
  const double bearing_three = std::atan2(three.y, three.x);
  scenario.obstacles.push_back(testing::Box((d_far - depth / 2) * std::cos(bearing_three),
                                            (d_far - depth / 2) * std::sin(bearing_three), bearing_three, depth,
                                            0.6, top));
  config::ScenarioConfig single = scenario;  // robot 2 in a single yellow collar instead
  single.robots[1].collar_bands.clear();
  single.robots[1].color = "yellow";
  for (const bool clean : {true, false}) {
    SCOPED_TRACE(clean ? "clean" : "noisy");
    const std::vector<Detection> found = Detect(scenario, clean);
    Tally tally;
    tally.Add(scenario, found, {2, 4});
    EXPECT_EQ(tally.misidentified, 0);
    EXPECT_EQ(tally.detected, 2);
    const auto of = [](const std::vector<Detection>& detections, int robot) -> std::optional<Detection> {
      for (const Detection& d : detections) {
        if (d.teammate == robot) return d;
      }
      return std::nullopt;
    };
    EXPECT_FALSE(of(found, 3)) << "one band is no identity";
    const std::optional<Detection> banded = of(found, 2);
    const std::optional<Detection> plain = of(Detect(single, clean), 2);
    ASSERT_TRUE(banded && plain);
    const Truth truth = TruthOf(scenario, 2);
    // The post biases both kinds of collar alike.
    EXPECT_NEAR(std::abs(std::remainder(banded->bearing - truth.bearing, 2 * kPi)),
                std::abs(std::remainder(plain->bearing - truth.bearing, 2 * kPi)), 0.2 * kPi / 180);
    EXPECT_NEAR(std::abs(banded->range - truth.range) / truth.range,
                std::abs(plain->range - truth.range) / truth.range, 0.01);
    // The post does hide part of the collar.
    EXPECT_GT(std::abs(std::remainder(plain->bearing - truth.bearing, 2 * kPi)), 0.3 * kPi / 180);
  }
  // And the two occluders do their part: without them both are seen.
  config::ScenarioConfig open = scenario;
  open.obstacles.clear();
  Tally tally;
  tally.Add(open, Detect(open, true), {2, 3, 4});
  EXPECT_EQ(tally.detected, 3);
}

// Single-colour and two-band teammates together: violet, teal and azure
// alone, four two-band collars from the other five colours ([red, blue]'s
// mixed boundary looks violet, a single teammate's colour here).
TEST(TwoBandCollars, MixedTeamOfSingleAndTwoBandCollars) {
  const std::vector<Bands> collars = {{"azure"},          {"violet"},       {"teal"},        {"red", "blue"},
                                      {"blue", "red"},    {"green", "yellow"}, {"yellow", "orange"}, {"orange", "green"}};
  const config::ScenarioConfig team = Team(collars, std::vector<config::Pose2>(8));
  Observer observer(team);
  std::mt19937 rng(23);
  for (const bool clean : {true, false}) {
    SCOPED_TRACE(clean ? "clean" : "noisy");
    Tally tally;
    for (int scene = 0; scene < 8; ++scene) {
      const config::ScenarioConfig scenario = Placed(team, testing::RingOfSevenTeammates(rng));
      tally.Add(scenario, observer.Detect(scenario, clean, scene), Teammates(8));
    }
    EXPECT_EQ(tally.misidentified, 0);
    EXPECT_EQ(tally.duplicated, 0);
    EXPECT_EQ(tally.detected, tally.expected);
    EXPECT_LE(tally.BearingRmsDeg(), 0.5);
    EXPECT_LE(tally.RangeRmsPct(), 3.0);
  }
}

// The boundary of [red, blue] is a column of violet pixel pairs where the
// bands' edge runs down the image (bearing 0 or 180 deg): it must not be
// read as the violet teammate (robot 2, placed far away on the other side).
// Measured: those columns are 2 px wide and the single-collar shape check
// refuses every one of them, raw and JPEG, 0.8-3.2 m; the detector's second
// guard (no single-colour blob inside a decoded collar's box) is not needed
// by these scenes.
TEST(TwoBandCollars, MixedBoundaryChromaIsNotAThirdTeammate) {
  const config::ScenarioConfig team = Team({{"azure"}, {"violet"}, {"red", "blue"}}, std::vector<config::Pose2>(3));
  Observer observer(team);
  for (const double range : {1.2, 1.6, 2.0, 2.4}) {
    SCOPED_TRACE(range);
    for (const double bearing : {0.0, kPi}) {
      const config::ScenarioConfig scenario = Placed(
          team, {{0.0, 0.0, 0.0}, {0.0, 1.5, 0.0}, {range * std::cos(bearing), range * std::sin(bearing), 0.7}});
      Tally tally;
      tally.Add(scenario, observer.Detect(scenario, false), {2, 3});
      EXPECT_EQ(tally.misidentified, 0);
      EXPECT_EQ(tally.duplicated, 0);
    }
  }
}

// The upper band is the outer one in the image (TeammateDetector's header:
// the normalized radius cos e / (ξ − sin e) grows with the elevation e), for
// other mirrors and a distorted calibration, and for collars above the
// viewpoint as well as below it: [red, green] and [green, red] are told
// apart in every case, and the upper band's blob is the farther from the
// principal point.
TEST(TwoBandCollars, UpperBandIsTheOuterOneForEveryMirrorAndCollarHeight) {
  config::CameraParams distorted;
  distorted.xi = 0.95;
  distorted.fx = 185.0;
  distorted.fy = 182.0;
  distorted.cx = 318.4;
  distorted.cy = 243.1;
  distorted.skew = 0.5;
  distorted.distortion = {-0.05, 0.01, 0.001, -0.0008};
  config::CameraParams hyperbolic;  // ξ < 1: a hyperbolic mirror
  hyperbolic.xi = 0.8;
  hyperbolic.fx = hyperbolic.fy = 150.0;
  config::CameraParams wide;        // ξ > 1
  wide.xi = 1.3;
  wide.fx = wide.fy = 240.0;
  const std::vector<Bands> collars = {{"azure"}, {"red", "green"}, {"green", "red"}};
  for (const auto& [name, camera] : {std::pair{"parabolic", config::CameraParams{}}, std::pair{"distorted", distorted},
                                     std::pair{"hyperbolic", hyperbolic}, std::pair{"xi 1.3", wide}}) {
    for (const double collar_height : {0.20, 0.55}) {
      SCOPED_TRACE(std::string(name) + ", collar at " + std::to_string(collar_height) + " m");
      config::ScenarioConfig team = Team(collars, std::vector<config::Pose2>(3));
      for (config::RobotConfig& robot : team.robots) {
        robot.camera = camera;
        robot.collar.height = collar_height;
      }
      Observer observer(team);
      int seen = 0;
      for (const auto& [two, three] : {std::pair{config::Pose2{1.2, 0.3, 0.0}, config::Pose2{-1.5, -0.4, 1.0}},
                                       std::pair{config::Pose2{-1.0, 0.5, 0.0}, config::Pose2{1.8, -0.2, 2.0}},
                                       std::pair{config::Pose2{1.6, -0.6, 0.5}, config::Pose2{-1.1, 0.2, 0.0}}}) {
        const config::ScenarioConfig scenario = Placed(team, {{0.0, 0.0, 0.0}, two, three});
        Tally tally;
        const std::vector<Detection> found = observer.Detect(scenario, false);
        tally.Add(scenario, found, {2, 3});
        EXPECT_EQ(tally.misidentified, 0);
        seen += tally.detected;
        const Eigen::Vector2d centre(camera.cx, camera.cy);
        for (const Detection& d : found) {
          // Each band's blob: the one of its colour nearest the collar's centroid.
          const auto radius_of = [&](int color) {
            double best = 1e9, radius = 0.0;
            for (const Blob& blob : observer.detector().LastBlobs()) {
              const Eigen::Vector2d at(blob.centroid_x, blob.centroid_y);
              const double distance = (at - Eigen::Vector2d(d.centroid_u, d.centroid_v)).norm();
              if (blob.color == color && distance < best) {
                best = distance;
                radius = (at - centre).norm();
              }
            }
            return radius;
          };
          EXPECT_GT(radius_of(d.color), radius_of(d.lower_color)) << "robot " << d.teammate;
        }
      }
      EXPECT_EQ(seen, 6);
    }
  }
}

// As formation_sim's EncodeJpeg (jpeg_frames_test's ToJpeg): YUYV -> BGR
// (OpenCV's BT.601) -> JPEG at quality 90.
omniform_msgs::frame_t ToJpeg(const omniform_msgs::frame_t& yuyv) {
  omniform_msgs::frame_t jpeg = yuyv;
  const cv::Mat packed(yuyv.height, yuyv.width, CV_8UC2, const_cast<std::uint8_t*>(yuyv.data.data()));
  cv::Mat bgr;
  cv::cvtColor(packed, bgr, cv::COLOR_YUV2BGR_YUYV);
  cv::imencode(".jpg", bgr, jpeg.data, {cv::IMWRITE_JPEG_QUALITY, 90});
  jpeg.size = static_cast<int32_t>(jpeg.data.size());
  jpeg.format = omniform_msgs::frame_t::FORMAT_JPEG;
  return jpeg;
}

// The accuracy of two-band against single collars on one grid of rendered
// positions: four teammates 90 deg apart at one range, the ring turned in
// 6 deg steps (15 turns), ranges 0.6-3.0 m; noisy frames, raw (YUYV) and
// JPEG. Single collars red, green, violet, teal (two colours whose boxes
// hold grey on one channel, two widened toward it on both); two-band
// collars the same colours in pairs, each pair both ways. Asserted: within
// 2 m, the single-collar bounds (0.5 deg, 3 % RMS; raw: every teammate
// seen, none misread). Printed: the table of the report.
TEST(TwoBandCollars, AccuracyAgainstSingleCollarsOverAGridOfPositions) {
  const std::vector<Bands> single = {{"azure"}, {"red"}, {"green"}, {"violet"}, {"teal"}};
  const std::vector<Bands> banded = {{"azure"}, {"red", "green"}, {"green", "red"}, {"violet", "teal"}, {"teal", "violet"}};
  const double ranges[] = {0.6, 0.8, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5, 3.0};
  std::printf("[ figures  ] %-6s %-8s %7s %6s %11s %11s %9s %9s\n", "frames", "collar", "range_m", "seen", "bearing_rms",
              "bearing_max", "range_rms", "range_max");
  for (const bool jpeg : {false, true}) {
    for (const bool two_band : {false, true}) {
      const config::ScenarioConfig team = Team(two_band ? banded : single, std::vector<config::Pose2>(5));
      sim::OmniRenderer renderer(Uncorrupted(team));
      TeammateDetector detector(team.robots[0].camera, team.colors, TeammatesOf(team, 1));
      FrameDecoder decoder(640, 480);
      Tally within_two_metres;
      for (const double range : ranges) {
        Tally tally;
        double bearing_max = 0.0, range_max = 0.0;
        for (int turn = 0; turn < 15; ++turn) {
          std::vector<config::Pose2> poses{{0.0, 0.0, 0.0}};
          for (int k = 0; k < 4; ++k) {
            const double bearing = (6.0 * turn + 90.0 * k) * kPi / 180.0;
            poses.push_back({range * std::cos(bearing), range * std::sin(bearing), 0.4 * k + 0.1 * turn});
          }
          const config::ScenarioConfig scenario = Placed(team, poses);
          sim::SimWorld world(scenario);
          omniform_msgs::frame_t frame;
          renderer.Render(1, world, turn, &frame);
          ImageView view;
          const omniform_msgs::frame_t sent = jpeg ? ToJpeg(frame) : frame;
          ASSERT_EQ(decoder.Decode(sent, &view), FrameStatus::kOk);
          std::vector<Detection> found;
          ASSERT_EQ(detector.Detect(view, &found), ImageStatus::kOk);
          tally.Add(scenario, found, {2, 3, 4, 5});
          if (range <= 2.0) within_two_metres.Add(scenario, found, {2, 3, 4, 5});
          for (const Detection& d : found) {
            const Truth truth = TruthOf(scenario, d.teammate);
            bearing_max = std::max(bearing_max, std::abs(std::remainder(d.bearing - truth.bearing, 2 * kPi)));
            range_max = std::max(range_max, std::abs(d.range - truth.range) / truth.range);
          }
        }
        EXPECT_EQ(tally.misidentified, 0) << range << " m";
        std::printf("[ figures  ] %-6s %-8s %7.2f %3d/%2d %7.3f deg %7.3f deg %7.2f %% %7.2f %%\n", jpeg ? "jpeg" : "raw",
                    two_band ? "two-band" : "single", range, tally.detected, tally.expected, tally.BearingRmsDeg(),
                    bearing_max * 180 / kPi, tally.RangeRmsPct(), 100 * range_max);
      }
      SCOPED_TRACE(std::string(jpeg ? "jpeg " : "raw ") + (two_band ? "two-band" : "single"));
      EXPECT_EQ(within_two_metres.misidentified, 0);
      if (!jpeg) {
        EXPECT_EQ(within_two_metres.detected, within_two_metres.expected);
      }
      EXPECT_LE(within_two_metres.BearingRmsDeg(), 0.5);
      EXPECT_LE(within_two_metres.RangeRmsPct(), 3.0);
      std::printf("[ figures  ] %-6s %-8s  <= 2 m %3d/%2d %7.3f deg %11s %7.2f %%\n", jpeg ? "jpeg" : "raw",
                  two_band ? "two-band" : "single", within_two_metres.detected, within_two_metres.expected,
                  within_two_metres.BearingRmsDeg(), "", within_two_metres.RangeRmsPct());
    }
  }
}

TEST(TwoBandCollars, DetectorRejectsInconsistentTwoBandTeammates) {
  const auto colors = config::DefaultColors();
  const auto error = [&colors](const std::vector<Teammate>& teammates) -> std::string {
    try {
      TeammateDetector detector(config::CameraParams{}, colors, teammates);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "<no exception>";
  };
  const config::CollarParams collar;
  EXPECT_THAT(error({{2, "red", collar, "red"}}), HasSubstr("robot 2's collar bands are both 'red'"));
  EXPECT_THAT(error({{2, "red", collar, "pink"}}), HasSubstr("robot 2's colour 'pink' is not in the palette"));
  EXPECT_THAT(error({{2, "red", collar, "green"}, {3, "red", collar, "green"}}),
              HasSubstr("robots 2 and 3 both wear bands 'red' over 'green'"));
  EXPECT_THAT(error({{2, "red", collar, "green"}, {3, "green", collar, {}}}),
              HasSubstr("'green' is robot 3's collar and a band of robot 2's"));
  EXPECT_EQ(error({{2, "red", collar, "green"}, {3, "green", collar, "red"}, {4, "blue", collar, {}}}),
            "<no exception>");
  TeammateDetectorParams bad;
  bad.max_band_range_mismatch = 0.0;
  EXPECT_THROW(TeammateDetector(config::CameraParams{}, colors, {}, bad), std::invalid_argument);
}

}  // namespace
}  // namespace omniform::vision
