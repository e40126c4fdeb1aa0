// The obstacle memory in the loop's conditions: the simulator's Box2D truck
// (lag, acceleration limit, curvature on the lagged speed, contacts) drives
// past and into boxes, the renderer draws each frame with its noise, and the
// memory is moved with the motion the truck *model* gives for the commands
// (FollowerMotionModel, as the obstacle detector agent does) — never with
// the truth. The truth judges: the truck's footprint clearance to the box.
#include "omniform/vision/obstacle_memory.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <stdexcept>

#include "omniform/controllers/config_adapters.h"
#include "omniform/estimators/follower_motion_model.h"
#include "vision/rendered_scene_util.h"

namespace omniform::vision {
namespace {

using testing::Box;
using testing::BoxCorners;
using testing::NearestOnPolygon;
using testing::Scenario;
using testing::ToBody;

constexpr double kPeriod = 0.05;  // s, the control period of the paper (20 Hz)

// The truth of one frame: the truck's footprint clearance to the box
// (separating distance of the two rectangles, 0 when touching) and the
// distance from the robot's centre to the box.
struct Truth {
  double clearance = 0.0;
  double distance = 0.0;
};

Truth TruthOf(const config::ScenarioConfig& scenario, const controllers::Pose& pose) {
  const config::Pose2 p{pose.x, pose.y, pose.theta};
  const std::vector<Eigen::Vector2d> box = BoxCorners(scenario.obstacles[0]);
  Truth truth;
  truth.distance = (NearestOnPolygon({pose.x, pose.y}, box) - Eigen::Vector2d(pose.x, pose.y)).norm();
  // The footprint is convex and so is the box: their distance is the least
  // distance of a corner of one to the other (or 0 when they overlap).
  const double hl = scenario.robots[0].truck.length / 2, hw = scenario.robots[0].truck.width / 2;
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  std::vector<Eigen::Vector2d> footprint;
  for (const auto& [u, v] : {std::pair{hl, hw}, {hl, -hw}, {-hl, -hw}, {-hl, hw}}) {
    footprint.emplace_back(pose.x + c * u - s * v, pose.y + s * u + c * v);
  }
  double least = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& corner : box) {
    const Eigen::Vector2d body = ToBody(p, corner);
    least = std::min(least, std::hypot(std::max(0.0, std::abs(body.x()) - hl), std::max(0.0, std::abs(body.y()) - hw)));
  }
  for (const Eigen::Vector2d& corner : footprint) least = std::min(least, (NearestOnPolygon(corner, box) - corner).norm());
  truth.clearance = least;
  return truth;
}

struct Tick {
  ObstacleReading single;   // the detector's reading of this frame alone
  ObstacleReading memory;   // with the memory
  Truth truth;
};

// Drives robot 1 of `scenario` with command(t) for `duration` s, one frame
// a control period, and reads each frame with and without the memory.
std::vector<Tick> Drive(const config::ScenarioConfig& scenario,
                        const std::function<controllers::VelocityCommand(double)>& command, double duration) {
  sim::SimWorld world(scenario);
  sim::OmniRenderer renderer(scenario);
  ObstacleDetector detector(scenario.robots[0]);
  ObstacleMemory memory;
  estimators::FollowerMotionModel model(controllers::TruckLimitsFromConfig(scenario.robots[0].truck));
  std::vector<Tick> ticks;
  estimators::FollowerCommand held{};  // the command in force since the last frame
  for (int k = 0; k * kPeriod <= duration; ++k) {
    omniform_msgs::frame_t frame;
    renderer.Render(1, world, k, &frame);
    Tick tick;
    EXPECT_EQ(detector.Detect(testing::View(frame), {}, &tick.single), FrameStatus::kOk);
    const Eigen::Vector3d motion =
        k == 0 ? Eigen::Vector3d::Zero() : model.Travel({{kPeriod, held}});
    tick.memory = memory.Update(detector, tick.single, motion);
    tick.truth = TruthOf(scenario, world.Truck(1).pose);
    ticks.push_back(tick);
    const controllers::VelocityCommand c = command(k * kPeriod);
    held = {c.v, c.omega};
    world.SetCommand(1, c);
    world.Step(kPeriod);
  }
  return ticks;
}

// Passing a box with 9–13 cm between the truck's side and the box
// (SD_oC's δ_o = 0.5 m from the centre puts the box in the blind band at the
// footprint's front corners): from rest, so the truck's lag is in play, and
// weaving, so the memory's points turn. Never a collision while the truck
// clears the box by more than the 5 cm margin plus the 2.5 cm dead
// reckoning allows; the single-frame reading does call it one (the band is
// real: the negative control). While the memory explains a hidden base, δ
// stays within the detector's 5 cm bound of the truth.
TEST(ObstacleMemory, BoxPassedInTheBlindBandIsNoCollision) {
  for (const double lateral : {0.24, 0.28}) {  // robot centre to the box's face: side clearance 0.09, 0.13 m
    config::ScenarioConfig scenario = Scenario({{-1.2, 0.25 + lateral, 0.0}});
    scenario.sensing.corruption_fraction = 0.0;
    scenario.obstacles.push_back(Box(0.0, 0.0, 0.0, 0.5, 0.5));
    const auto ticks = Drive(
        scenario, [](double t) { return controllers::VelocityCommand{0.3, 0.04 * std::cos(2.0 * t)}; }, 8.0);
    int single_collisions = 0, explained_frames = 0, false_alarms = 0;
    double worst_error = 0.0;
    for (const Tick& tick : ticks) {
      if (tick.single.collision) ++single_collisions;
      if (tick.truth.clearance < 0.075) continue;  // margin + dead reckoning: either reading is defensible
      if (tick.memory.collision) ++false_alarms;
      if (tick.single.collision && tick.memory.valid && !tick.memory.collision) {
        ++explained_frames;
        worst_error = std::max(worst_error, std::abs(tick.memory.distance - tick.truth.distance));
      }
    }
    double least = std::numeric_limits<double>::infinity();
    for (const Tick& tick : ticks) least = std::min(least, tick.truth.clearance);
    std::printf("[ figures  ] side %.2f m: least clearance %.3f m; single-frame collisions %d, with memory %d, "
                "explained %d frames, worst delta error %.3f m\n",
                lateral - 0.15, least, single_collisions, false_alarms, explained_frames, worst_error);
    ASSERT_GE(least, 0.075) << "the scene must pass the box, not touch it";
    EXPECT_GE(single_collisions, 5) << "the box must enter the blind band (negative control)";
    EXPECT_EQ(false_alarms, 0);
    EXPECT_GE(explained_frames, 5);
    EXPECT_LE(worst_error, 0.05);
  }
}

// Driving into a box face: the memory brings the face to the bumper with the
// model's motion, so the collision is flagged once the clearance is within
// the margin (5 cm, plus 2.5 cm of dead reckoning), not earlier than 5 + 3 cm,
// and it stays flagged while the truck is held against the box (the model
// still moves it forwards).
TEST(ObstacleMemory, DrivingIntoABoxIsACollisionAtTheMargin) {
  config::ScenarioConfig scenario = Scenario({{-1.2, 0.05, 0.0}});
  scenario.sensing.corruption_fraction = 0.0;
  scenario.obstacles.push_back(Box(0.0, 0.0, 0.0, 0.5, 0.8));
  const auto ticks = Drive(scenario, [](double) { return controllers::VelocityCommand{0.25, 0.0}; }, 5.0);
  int first = -1;
  for (std::size_t k = 0; k < ticks.size(); ++k) {
    if (ticks[k].memory.collision) {
      first = static_cast<int>(k);
      break;
    }
  }
  ASSERT_GE(first, 0) << "a truck driven into a box must flag a collision";
  const double at_flag = ticks[static_cast<std::size_t>(first)].truth.clearance;
  std::printf("[ figures  ] driving into a face: first collision at true clearance %.3f m (t = %.2f s)\n", at_flag,
              first * kPeriod);
  EXPECT_LE(at_flag, 0.075);
  for (std::size_t k = static_cast<std::size_t>(first); k < ticks.size(); ++k) {
    EXPECT_TRUE(ticks[k].memory.collision) << "flag dropped at t = " << k * kPeriod << " s, clearance "
                                           << ticks[k].truth.clearance;
  }
  EXPECT_LE(ticks.back().truth.clearance, 0.02) << "the truck must end at the box";
}

// A box already in the blind band when the memory starts (nothing seen it
// before): the hidden base is unexplained, so the reading stays the
// detector's — a collision (the safe reading), frame after frame while the
// robot stands.
TEST(ObstacleMemory, HiddenBaseNothingExplainsStaysACollision) {
  config::ScenarioConfig scenario = Scenario({{-0.25 - 0.35, 0.0, 0.0}});  // bumper 0.10 m from the face
  scenario.sensing.corruption_fraction = 0.0;
  scenario.obstacles.push_back(Box(0.0, 0.0, 0.0, 0.5, 0.8));
  const auto ticks = Drive(scenario, [](double) { return controllers::VelocityCommand{0.0, 0.0}; }, 1.0);
  for (const Tick& tick : ticks) {
    ASSERT_TRUE(tick.single.collision) << "the face must be in the blind band";
    EXPECT_TRUE(tick.memory.collision);
  }
}

TEST(ObstacleMemory, RefusesBadParameters) {
  const auto refused = [](const std::function<void(ObstacleMemoryParams&)>& change) {
    ObstacleMemoryParams params;
    change(params);
    EXPECT_THROW(ObstacleMemory{params}, std::invalid_argument);
  };
  refused([](ObstacleMemoryParams& p) { p.explain_angle = 0.0; });
  refused([](ObstacleMemoryParams& p) { p.band_tolerance = -0.01; });
  refused([](ObstacleMemoryParams& p) { p.max_travel = std::nan(""); });
  refused([](ObstacleMemoryParams& p) { p.max_turn = 0.0; });
}

}  // namespace
}  // namespace omniform::vision
