// The distributed-manipulation metrics and verdict (§VI-B.4, run_metrics.h):
// which trucks touch the box (SIM.OBJECT_TRUTH contact_robots), the
// contact-all fraction, and that touching a carried object is no collision
// while touching an obstacle, another truck or an object not carried is.
// Runs made by hand in memory, three trucks side by side driving along x.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "omniform/report/run_metrics.h"
#include "report_test_util.h"

namespace omniform::report {
namespace {

constexpr double kTick = 0.05;  // [s]
constexpr int kTicks = 400;     // 20 s
constexpr double kSpeed = 0.2;  // [m/s]

struct HandRun {
  RunLog log;
  ReportOptions options;
};

// Three trucks 1 m apart in y, driving along x at kSpeed; one box at
// x = 10 m that `touching(t)` says who touches. Settle 5 s.
template <typename Touching>
HandRun MakeRun(bool carried, Touching touching, double robot3_y = -1.0) {
  HandRun run;
  run.options.settle = 5.0;
  config::ObjectConfig box;
  box.x = 10.0;
  box.carried = carried;
  run.options.objects = {box};
  run.options.obstacles_known = true;
  for (int k = 0; k < kTicks; ++k) {
    const double t = k * kTick;
    const int64_t utime = static_cast<int64_t>(k) * 50'000;
    for (int robot = 1; robot <= 3; ++robot) {
      omniform_msgs::pose_truth_t truth{};
      truth.utime = utime;
      truth.robot = robot;
      truth.tick = k;
      truth.x = kSpeed * t;
      truth.y = robot == 3 ? robot3_y : 1.0 - (robot - 1);
      truth.v = kSpeed;
      truth.frame_corruption = omniform_msgs::pose_truth_t::FRAME_NONE;
      run.log.truths.push_back(truth);
    }
    omniform_msgs::object_truth_t object = testing::ObjectTouchedBy(k, utime, touching(t));
    object.x = 10.0;
    run.log.object_truths.push_back(object);
  }
  return run;
}

RunMetrics Metrics(const HandRun& run) { return ComputeRunMetrics(run.log, BuildRunSeries(run.log, 0.1), run.options); }

TEST(CarriedObjectMetrics, ContactAllCountsOnlySamplesInWhichEveryTruckTouches) {
  // After the 5 s settle: 15 s; all three touch except in [8, 9.5) s, where
  // R3 lets go (R1 and R2 still touch), and in [12, 13) s, where nobody does.
  const HandRun run = MakeRun(true, [](double t) -> std::vector<int> {
    if (t >= 12.0 - 1e-9 && t < 13.0 - 1e-9) return {};
    if (t >= 8.0 - 1e-9 && t < 9.5 - 1e-9) return {1, 2};
    return {1, 2, 3};
  });
  const RunMetrics m = Metrics(run);
  ASSERT_TRUE(m.object_contact_fraction && m.object_contact_all_fraction);
  // 300 samples after settle; 20 without contact, 30 + 20 without all three.
  EXPECT_NEAR(*m.object_contact_fraction, 280.0 / 300.0, 1e-12);
  EXPECT_NEAR(*m.object_contact_all_fraction, 250.0 / 300.0, 1e-12);
}

TEST(CarriedObjectMetrics, TouchingTheCarriedBoxIsNoCollision) {
  const HandRun run = MakeRun(true, [](double t) -> std::vector<int> {
    if (t < 3.0) return {2};  // on and off: onsets that would count for an object not carried
    return {1, 2, 3};
  });
  const RunMetrics m = Metrics(run);
  ASSERT_TRUE(m.collisions_robot_object && m.collisions_robot_obstacle && m.collisions_robot_robot);
  EXPECT_EQ(0, *m.collisions_robot_object);
  EXPECT_EQ(0, *m.collisions_robot_obstacle);
  EXPECT_EQ(0, *m.collisions_robot_robot);
  EXPECT_THAT(m.verdict, ::testing::Not(::testing::HasSubstr("collisions")));
  EXPECT_NEAR(*m.object_contact_all_fraction, 1.0, 1e-12);
}

TEST(CarriedObjectMetrics, TouchingAnObjectNotCarriedIsACollisionOncePerOnset) {
  // R2 touches from 6 s to 7 s and again from 10 s on; R3 from 15 s on: three onsets.
  const HandRun run = MakeRun(false, [](double t) -> std::vector<int> {
    std::vector<int> robots;
    if ((t >= 6.0 - 1e-9 && t < 7.0 - 1e-9) || t >= 10.0 - 1e-9) robots.push_back(2);
    if (t >= 15.0 - 1e-9) robots.push_back(3);
    return robots;
  });
  const RunMetrics m = Metrics(run);
  ASSERT_TRUE(m.collisions_robot_object);
  EXPECT_EQ(3, *m.collisions_robot_object);
  ASSERT_TRUE(m.success);
  EXPECT_FALSE(*m.success);
  EXPECT_THAT(m.verdict, ::testing::HasSubstr("collisions robot_object 3"));
}

TEST(CarriedObjectMetrics, CarryingABoxDoesNotExcuseAnObstacleOrATeammate) {
  // The box is carried and touched by all; an obstacle stands in R1's way
  // (x = 2 m, R1 reaches it at 10 s), and R3 drives over R2 (same y).
  HandRun run = MakeRun(true, [](double) -> std::vector<int> { return {1, 2, 3}; }, 0.0);
  config::ObstacleConfig wall;
  wall.type = config::ObstacleType::kBox;
  wall.x = 2.0;
  wall.y = 1.0;
  wall.length = 0.2;
  wall.width = 0.2;
  run.options.obstacles = {wall};
  const RunMetrics m = Metrics(run);
  ASSERT_TRUE(m.collisions_robot_obstacle && m.collisions_robot_robot && m.collisions_robot_object);
  EXPECT_EQ(1, *m.collisions_robot_obstacle);
  EXPECT_EQ(1, *m.collisions_robot_robot);
  EXPECT_EQ(0, *m.collisions_robot_object);
  ASSERT_TRUE(m.success);
  EXPECT_FALSE(*m.success);
  EXPECT_THAT(m.verdict, ::testing::HasSubstr("collisions robot_robot 1"));
  EXPECT_THAT(m.verdict, ::testing::HasSubstr("collisions robot_obstacle 1"));
}

}  // namespace
}  // namespace omniform::report
