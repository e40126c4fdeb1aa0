#include "omniform/replay/output_comparison.h"

#include <gtest/gtest.h>

#include <cmath>

namespace omniform::replay {
namespace {

omniform_msgs::command_t Command(int robot, int64_t tick, double v, double omega) {
  omniform_msgs::command_t c{};
  c.robot = robot;
  c.tick = tick;
  c.v = v;
  c.omega = omega;
  return c;
}

RunOutputs Commands(int robot, int ticks) {
  RunOutputs outputs;
  for (int k = 0; k < ticks; ++k) {
    outputs.robots[robot].commands[k] = Command(robot, k, 0.1 * k, -0.01 * k);
  }
  return outputs;
}

ComparisonScope Scope(int robot, int ticks) {
  ComparisonScope scope;
  for (int k = 0; k < ticks; ++k) scope.ticks[robot].insert(k);
  return scope;
}

const ChannelDiff& Channel(const std::vector<ChannelDiff>& diffs, const std::string& name) {
  for (const ChannelDiff& d : diffs) {
    if (d.channel == name) return d;
  }
  static const ChannelDiff kNone{};
  ADD_FAILURE() << "no channel " << name;
  return kNone;
}

TEST(CompareOutputs, IdenticalOutputsHaveNoDifference) {
  const auto diffs = CompareOutputs(Commands(2, 10), Commands(2, 10), Scope(2, 10));
  EXPECT_TRUE(Identical(diffs));
  EXPECT_EQ(Channel(diffs, "R2.CMD").compared, 10);
  EXPECT_EQ(Channel(diffs, "R2.CMD").first_tick, -1);
  EXPECT_EQ(diffs.size(), 5u);  // CMD, MODE, DETECTIONS, OBSTACLE, LEADER_ESTIMATE; no team without robot 1
}

TEST(CompareOutputs, OneUlpInOmegaIsADifferenceAtItsTick) {
  RunOutputs replayed = Commands(2, 10);
  double& omega = replayed.robots[2].commands[6].omega;
  omega = std::nextafter(omega, 1.0);
  const auto diffs = CompareOutputs(Commands(2, 10), replayed, Scope(2, 10));
  const ChannelDiff& cmd = Channel(diffs, "R2.CMD");
  EXPECT_EQ(cmd.differing, 1);
  EXPECT_EQ(cmd.first_tick, 6);
  // -0.06 and its neighbour towards 1, printed with 17 significant digits.
  EXPECT_EQ(cmd.first_detail, "omega -0.059999999999999998 (log) vs -0.059999999999999991 (replay)");
  EXPECT_FALSE(Identical(diffs));
}

TEST(CompareOutputs, SignedZerosDifferBitwise) {
  RunOutputs logged = Commands(2, 1);
  RunOutputs replayed = Commands(2, 1);
  logged.robots[2].commands[0].v = 0.0;
  replayed.robots[2].commands[0].v = -0.0;
  const auto diffs = CompareOutputs(logged, replayed, Scope(2, 1));
  EXPECT_EQ(Channel(diffs, "R2.CMD").differing, 1);
}

TEST(CompareOutputs, MissingAndExtraKeysCountOnlyInScope) {
  RunOutputs logged = Commands(3, 10);
  RunOutputs replayed = Commands(3, 10);
  replayed.robots[3].commands.erase(4);           // the replay did not answer tick 4
  logged.robots[3].commands.erase(8);             // the log lost tick 8's command
  replayed.robots[3].commands.erase(9);           // tick 9 not replayed: out of scope
  ComparisonScope scope = Scope(3, 9);
  const auto diffs = CompareOutputs(logged, replayed, scope);
  const ChannelDiff& cmd = Channel(diffs, "R3.CMD");
  EXPECT_EQ(cmd.compared, 9);
  EXPECT_EQ(cmd.differing, 2);
  EXPECT_EQ(cmd.first_tick, 4);
  EXPECT_EQ(cmd.first_detail, "missing in the replay");
}

TEST(CompareOutputs, ModeStringsAndFormationChangesAreCompared) {
  RunOutputs logged;
  RunOutputs replayed;
  omniform_msgs::mode_t mode{};
  mode.robot = 1;
  mode.tick = 3;
  mode.mode = "formation/SBC";
  logged.robots[1].modes[3] = mode;
  mode.mode = "obstacle/SDoC";
  replayed.robots[1].modes[3] = mode;
  omniform_msgs::formation_t formation{};
  formation.seq = 1;
  formation.shape = "in_line";
  formation.tick = 2;
  logged.formations[1] = formation;
  ComparisonScope scope = Scope(1, 10);
  scope.team = true;
  const auto diffs = CompareOutputs(logged, replayed, scope);
  const ChannelDiff& modes = Channel(diffs, "R1.MODE");
  EXPECT_EQ(modes.first_tick, 3);
  EXPECT_EQ(modes.first_detail, R"(mode "formation/SBC" (log) vs "obstacle/SDoC" (replay))");
  const ChannelDiff& formations = Channel(diffs, "TEAM.FORMATION");
  EXPECT_EQ(formations.differing, 1);
  EXPECT_EQ(formations.first_tick, 2);
  EXPECT_EQ(formations.first_detail, "missing in the replay");
}

}  // namespace
}  // namespace omniform::replay
