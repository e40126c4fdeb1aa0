// Wiring of the safety filter in the follower's controller agent over
// memq:// (formation/controller_agents.h): with safety.enabled the command
// of a frame whose detections put a teammate right ahead is braked and
// flagged, a clear frame's is not, a rejected frame holds the last
// perception; without it the same inputs drive on. A robot held there while
// its law asks to move is told so after 3/γ (safety/safety_hold.h) and backs
// away (the collision recovery, its MODE saying why).
#include <gtest/gtest.h>

#include <cmath>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "agents/test_util.h"
#include "omniform/formation/controller_agents.h"

namespace omniform::formation {
namespace {

using omniform::testing::WaitFor;

template <typename Message>
class Collector final : public agents::LiveObject {
 public:
  Collector(agents::Bus& bus, agents::Clock& clock, const std::string& channel) : LiveObject("collector", bus, clock) {
    Subscribe<Message>(channel, [this](const Message& m) {
      std::lock_guard lock(mutex_);
      messages_.push_back(m);
    });
  }
  ~Collector() override { Stop(); }
  std::vector<Message> messages() {
    std::lock_guard lock(mutex_);
    return messages_;
  }

 private:
  std::mutex mutex_;
  std::vector<Message> messages_;
};
using CommandCollector = Collector<omniform_msgs::command_t>;

omniform_msgs::detection_t Seen(int teammate, double range, double bearing) {
  omniform_msgs::detection_t d{};
  d.teammate = teammate;
  d.range = range;
  d.bearing = bearing;
  return d;
}

struct AgentRun {
  std::vector<omniform_msgs::command_t> commands;
  uint64_t interventions = 0;
};

// Robot 2 follows R1, estimated 3 m straight ahead (so the law drives on);
// frames 1–3 see R3 0.7 m ahead (P at 0.6 m from it: on D_s), frame 4 is
// rejected, frame 5 sees R3 far to the side.
// paper_switching with the filter on or off (D_s 0.6 m, γ 1).
config::ScenarioConfig Scenario(bool safety_enabled) {
  config::ScenarioConfig scenario =
      config::LoadScenarioConfig(std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml");
  scenario.safety.enabled = safety_enabled;
  scenario.safety.min_distance = 0.6;
  scenario.safety.gamma = 1.0;
  return scenario;
}

// Frame `tick` of robot 2 (ΔT = 50 ms): R1 estimated 3 m straight ahead and
// standing (the law drives on towards it), and these detections.
void PublishFrame(agents::Bus& bus, int64_t tick, std::vector<omniform_msgs::detection_t> detections,
                  bool rejected = false) {
  omniform_msgs::leader_estimate_t e{};
  e.utime = tick * 50000;
  e.robot = 2;
  e.leader = 1;
  e.tick = tick;
  e.status = omniform_msgs::leader_estimate_t::STATUS_TRACKING;
  e.rho = 3.0;
  e.beta = 0.0;
  e.leader_v = 0.0;
  bus.Publish("R2.LEADER_ESTIMATE", e);
  omniform_msgs::detections_t d{};
  d.robot = 2;
  d.tick = tick;
  d.utime = tick * 50000;
  d.frame_rejected = rejected;
  d.detections = std::move(detections);
  d.num_detections = static_cast<int16_t>(d.detections.size());
  bus.Publish("R2.DETECTIONS", d);
}

AgentRun Drive(bool safety_enabled) {
  const config::ScenarioConfig scenario = Scenario(safety_enabled);
  agents::Bus bus("memq://");
  agents::WallClock clock;
  FollowerController two(bus, clock, scenario, 2, {1});
  CommandCollector commands(bus, clock, "R2.CMD");
  bus.Start();
  two.Start();
  commands.Start();
  for (int64_t tick = 1; tick <= 5; ++tick) {
    std::vector<omniform_msgs::detection_t> seen;
    if (tick <= 3) seen = {Seen(1, 3.0, 0.0), Seen(3, 0.7, 0.0)};
    if (tick == 5) seen = {Seen(1, 3.0, 0.0), Seen(3, 2.0, 1.5)};
    PublishFrame(bus, tick, seen, tick == 4);
  }
  EXPECT_TRUE(WaitFor([&] { return commands.messages().size() == 5; }));
  two.Stop();
  return {commands.messages(), two.safety_interventions()};
}

TEST(SafetyAgent, BrakesForATeammateAheadAndSaysSo) {
  const AgentRun off = Drive(false);
  const AgentRun on = Drive(true);
  ASSERT_EQ(off.commands.size(), 5u);
  ASSERT_EQ(on.commands.size(), 5u);
  EXPECT_EQ(off.interventions, 0u);
  for (const auto& c : off.commands) EXPECT_FALSE(c.safety_intervened);
  // Without the filter the law drives on towards R1 (through R3).
  EXPECT_GT(off.commands[2].v, 0.05);
  for (int k = 0; k < 4; ++k) {
    // Frames 1–3 see R3 on D_s: no approach (v ≤ 0); frame 4's held perception
    // (moved by the robot's own stop) still does.
    EXPECT_TRUE(on.commands[k].safety_intervened) << "frame " << k + 1;
    EXPECT_LE(on.commands[k].v, 1e-9) << "frame " << k + 1;
  }
  // Frame 5: R3 is far to the side: the law's command passes unchanged.
  EXPECT_FALSE(on.commands[4].safety_intervened);
  EXPECT_EQ(on.interventions, 4u);
}

// R3 stays 0.7 m straight ahead (P on D_s) for 5 s of frames while the law
// asks to drive on to R1: after 3/γ = 3 s of standing the robot is told it
// is held and backs away from R3.
TEST(SafetyAgent, AHeldRobotBacksAwayAfterThreeTimeConstants) {
  const config::ScenarioConfig scenario = Scenario(true);
  agents::Bus bus("memq://");
  agents::WallClock clock;
  FollowerController two(bus, clock, scenario, 2, {1});
  CommandCollector commands(bus, clock, "R2.CMD");
  Collector<omniform_msgs::mode_t> modes(bus, clock, "R2.MODE");
  bus.Start();
  two.Start();
  commands.Start();
  modes.Start();
  constexpr int64_t kFrames = 100;  // 5 s at ΔT = 50 ms
  for (int64_t tick = 1; tick <= kFrames; ++tick) {
    PublishFrame(bus, tick, {Seen(1, 3.0, 0.0), Seen(3, 0.7, 0.0)});
    // In step with the agent: a frame's answer before the next frame.
    ASSERT_TRUE(WaitFor([&] { return commands.messages().size() == static_cast<size_t>(tick); }));
  }
  // R2.MODE reaches its collector on the collector's own thread, after the
  // command of the same frame may have: wait for the recovery's record.
  const auto recovering = [&] {
    for (const omniform_msgs::mode_t& m : modes.messages()) {
      if (m.mode == "CollisionRecovery") return true;
    }
    return false;
  };
  EXPECT_TRUE(WaitFor(recovering));
  two.Stop();
  const std::vector<omniform_msgs::command_t> c = commands.messages();
  int64_t recovery_tick = 0;
  for (const omniform_msgs::mode_t& m : modes.messages()) {
    if (m.mode == "CollisionRecovery") {
      recovery_tick = m.tick;
      EXPECT_NE(m.guard.find("held by the safety filter"), std::string::npos) << m.guard;
      break;
    }
  }
  // Held from frame 1 (3 s = 60 frames), named on frame 61, answered on 62.
  EXPECT_EQ(recovery_tick, 62);
  for (int64_t k = 1; k < 61; ++k) EXPECT_LE(c[static_cast<size_t>(k - 1)].v, 1e-9) << "frame " << k;
  // Backing off: straight away from R3, in reverse (nothing behind), within
  // the manoeuvre's back-off second (the law's acceleration ramp starts from
  // its own last command, which the filter had refused: about half a second).
  ASSERT_GE(c.size(), 90u);
  EXPECT_LT(c[80].v, -0.05);
  // Then the nose swung away from R3 (ahead, β = 0: turning right in reverse).
  EXPECT_LT(c[86].omega, -0.1);
}

}  // namespace
}  // namespace omniform::formation
