#include "omniform/formation/formation_coordinator.h"

#include <gtest/gtest.h>

#include <random>

#include "omniform/config/scenario_config.h"

namespace omniform::formation {
namespace {

constexpr double kPi = 3.14159265358979323846;

config::FormationsConfig Formations() {
  config::FormationsConfig f;
  f.initial = "triangle";
  f.on_obstacle = "in_line";
  f.switch_distance = 1.5;
  f.ahead_half_angle = kPi / 4;
  f.clear_time = 2.0;
  return f;
}

TEST(FormationCoordinator, TriangleToInLineAndBack) {
  FormationCoordinator coordinator(Formations(), 0.05);
  EXPECT_EQ("triangle", coordinator.current().formation);
  const ObstacleObservation ahead{true, 1.2, 0.2, false};
  const ObstacleObservation none{false, 0, 0, false};
  auto d = coordinator.Update(0.0, none);
  EXPECT_EQ("triangle", d.formation);
  d = coordinator.Update(1.0, ahead);
  EXPECT_TRUE(d.changed);
  EXPECT_EQ("in_line", d.formation);
  EXPECT_EQ(1, d.seq);
  // Clear, but not yet for clear_s.
  EXPECT_EQ("in_line", coordinator.Update(2.0, none).formation);
  EXPECT_EQ("in_line", coordinator.Update(2.9, none).formation);
  d = coordinator.Update(3.0, none);
  EXPECT_EQ("triangle", d.formation);
  EXPECT_EQ(2, d.seq);
  EXPECT_TRUE(d.changed);
}

TEST(FormationCoordinator, ObstaclesBesideOrBehindDoNotSwitch) {
  FormationCoordinator coordinator(Formations(), 0.05);
  EXPECT_EQ("triangle", coordinator.Update(0.0, {true, 0.5, kPi / 2, false}).formation);
  EXPECT_EQ("triangle", coordinator.Update(0.1, {true, 0.5, kPi, false}).formation);
  EXPECT_EQ("triangle", coordinator.Update(0.2, {true, 2.0, 0.0, false}).formation);
  EXPECT_EQ(0, coordinator.current().seq);
}

// §VI-B.3: inside the passage its walls are abeam of R1 and, on the way out,
// behind it: the team stays in line until none is within switch_distance +
// hysteresis for clear_s, and only then goes back to the triangle.
TEST(FormationCoordinator, StaysInLineWhileThePassageIsBesideOrBehind) {
  FormationCoordinator coordinator(Formations(), 0.05);
  EXPECT_EQ("in_line", coordinator.Update(0.0, {true, 1.2, 0.0, false}).formation);
  for (int k = 1; k <= 100; ++k) {  // 5 s between the walls, 0.45 m abeam
    EXPECT_EQ("in_line", coordinator.Update(0.05 * k, {true, 0.45, (k % 2 ? 1 : -1) * kPi / 2, false}).formation);
  }
  EXPECT_EQ("in_line", coordinator.Update(6.0, {true, 1.5, kPi, false}).formation);  // leaving: behind
  EXPECT_EQ("in_line", coordinator.Update(7.0, {true, 1.6, kPi, false}).formation);  // beyond 1.55 m: timer runs
  EXPECT_EQ("in_line", coordinator.Update(7.9, {false, 0, 0, false}).formation);
  const auto d = coordinator.Update(8.0, {false, 0, 0, false});  // clear_s after it was last near (6.0 s)
  EXPECT_EQ("triangle", d.formation);
  EXPECT_EQ(2, d.seq);
}

TEST(FormationCoordinator, NoiseAtTheSwitchDistanceDoesNotChatter) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 0.01);
  FormationCoordinator coordinator(Formations(), 0.05);
  // The leader approaches an obstacle and then hovers about 1.5 m from it.
  for (int k = 0; k < 400; ++k) {
    const double distance = std::max(1.5, 3.0 - 0.01 * k) + noise(rng);
    coordinator.Update(0.05 * k, {true, distance, 0.0, false});
  }
  EXPECT_EQ(1, coordinator.current().seq);
}

TEST(FormationCoordinator, WithoutOnObstacleNeverSwitches) {
  config::FormationsConfig f = Formations();
  f.on_obstacle = "";
  FormationCoordinator coordinator(f, 0.05);
  EXPECT_EQ("triangle", coordinator.Update(0.0, {true, 0.3, 0.0, false}).formation);
}

// The paper's Figs. 11-12 scenario keeps its triangle past the obstacle;
// with the §VI-B.3 passage setting the same reading switches to in_line.
TEST(FormationCoordinator, ReadsItsSettingsFromThePaperConfig) {
  config::ScenarioConfig scenario =
      config::LoadScenarioConfig(std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml");
  const ObstacleObservation ahead{true, scenario.formations.switch_distance * 0.5, 0.0, false};
  FormationCoordinator keeping(scenario.formations, scenario.switching.hysteresis);
  EXPECT_EQ(scenario.formations.initial, keeping.current().formation);
  EXPECT_EQ("triangle", keeping.Update(0.0, ahead).formation);
  scenario.formations.on_obstacle = "in_line";
  FormationCoordinator passing(scenario.formations, scenario.switching.hysteresis);
  EXPECT_EQ("in_line", passing.Update(0.0, ahead).formation);
}

}  // namespace
}  // namespace omniform::formation
