// Wiring of the control agents over memq://: inputs of a frame in, one
// command of that frame out, modes published, formations followed.
#include "omniform/formation/controller_agents.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "agents/test_util.h"

namespace omniform::formation {
namespace {

using omniform::testing::WaitFor;
constexpr double kPi = 3.14159265358979323846;

config::ScenarioConfig Paper() {
  return config::LoadScenarioConfig(std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml");
}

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

omniform_msgs::leader_estimate_t Estimate(int follower, int leader, int64_t tick, double rho, double beta) {
  omniform_msgs::leader_estimate_t e{};
  e.utime = tick * 50000;
  e.robot = follower;
  e.leader = leader;
  e.tick = tick;
  e.status = omniform_msgs::leader_estimate_t::STATUS_TRACKING;
  e.rho = rho;
  e.beta = beta;
  e.leader_v = 0.3;
  return e;
}

TEST(ControllerAgents, FollowerAnswersEachCompleteFrameOnce) {
  const config::ScenarioConfig scenario = Paper();
  agents::Bus bus("memq://");
  agents::WallClock clock;
  FollowerController three(bus, clock, scenario, 3, {1, 2});
  Collector<omniform_msgs::command_t> commands(bus, clock, "R3.CMD");
  Collector<omniform_msgs::mode_t> modes(bus, clock, "R3.MODE");
  bus.Start();
  three.Start();
  commands.Start();
  modes.Start();
  const auto frame = [&](int64_t tick) {
    omniform_msgs::detections_t d{};
    d.robot = 3;
    d.tick = tick;
    d.utime = tick * 50000;
    bus.Publish("R3.DETECTIONS", d);
  };
  // What must not be answered is checked by what is answered after it: the
  // commands come from one thread, in order, so when frame 5's command is
  // the first to arrive, none came for frame 4 (however slow the delivery).
  // Frame 4 with R1's estimate only: incomplete, no command.
  frame(4);
  bus.Publish("R3.LEADER_ESTIMATE", Estimate(3, 1, 4, 1.0, 2.6));
  // Frame 5's estimates complete before its detections: not answered
  // without its own frame's detections either; frame 4 is dropped for good.
  bus.Publish("R3.LEADER_ESTIMATE", Estimate(3, 2, 5, 1.0, -2.6));
  bus.Publish("R3.LEADER_ESTIMATE", Estimate(3, 1, 5, 1.0, 2.6));
  frame(5);
  ASSERT_TRUE(WaitFor([&] { return commands.messages().size() >= 1; }));
  EXPECT_EQ(5, commands.messages()[0].tick);
  EXPECT_EQ(250000, commands.messages()[0].utime);
  ASSERT_TRUE(WaitFor([&] { return !modes.messages().empty(); }));
  EXPECT_EQ("S13S23C", modes.messages().back().mode);
  EXPECT_EQ(1u, three.dropped_frames());
  // A late estimate of frame 4 is ignored: the next command is frame 6's.
  bus.Publish("R3.LEADER_ESTIMATE", Estimate(3, 2, 4, 1.0, -2.6));
  bus.Publish("R3.LEADER_ESTIMATE", Estimate(3, 1, 6, 1.0, 2.6));
  bus.Publish("R3.LEADER_ESTIMATE", Estimate(3, 2, 6, 1.0, -2.6));
  frame(6);
  ASSERT_TRUE(WaitFor([&] { return commands.messages().size() >= 2; }));
  const auto answered = commands.messages();
  ASSERT_EQ(2u, answered.size());
  EXPECT_EQ(5, answered[0].tick);
  EXPECT_EQ(6, answered[1].tick);
}

// docs/DESIGN.md "Hybrid modes": a prediction is used until the estimator
// calls the track lost (a run of rejected or gated frames is the loop's
// normal lot); a LOST estimate is not: the leader counts as lost, the
// follower goes to the defined mode (autonomous navigation towards where it
// last put the leader), and comes back when fresh estimates return.
TEST(ControllerAgents, PredictionsAreUsedLostEstimatesAreNot) {
  const config::ScenarioConfig scenario = Paper();
  agents::Bus bus("memq://");
  agents::WallClock clock;
  FollowerController two(bus, clock, scenario, 2, {1}, ControllerAgentParams{});
  Collector<omniform_msgs::command_t> commands(bus, clock, "R2.CMD");
  Collector<omniform_msgs::mode_t> modes(bus, clock, "R2.MODE");
  bus.Start();
  two.Start();
  commands.Start();
  modes.Start();
  const auto frame = [&](int64_t tick, int8_t status, double since_measurement) {
    omniform_msgs::detections_t d{};
    d.robot = 2;
    d.tick = tick;
    d.utime = tick * 50000;
    omniform_msgs::leader_estimate_t e = Estimate(2, 1, tick, 1.0, kPi - 0.5);
    e.status = status;
    e.seconds_since_measurement = since_measurement;
    bus.Publish("R2.LEADER_ESTIMATE", e);
    bus.Publish("R2.DETECTIONS", d);
  };
  using E = omniform_msgs::leader_estimate_t;
  frame(1, E::STATUS_TRACKING, 0.0);
  frame(2, E::STATUS_PREDICTING, 0.20);
  frame(3, E::STATUS_PREDICTING, 0.60);  // six frames without a measurement: still a track
  frame(4, E::STATUS_LOST, 1.05);
  frame(5, E::STATUS_TRACKING, 0.0);
  ASSERT_TRUE(WaitFor([&] { return commands.messages().size() == 5; }));
  const auto sent = commands.messages();
  EXPECT_GT(sent[1].v, 0.0);
  EXPECT_GT(sent[2].v, 0.0);
  // AutonNavig: the lost estimate is not used as a formation leader; the
  // robot heads for where it last put the leader (dead-reckoned, 1 m off at
  // its standoff: slowly), within the truck's acceleration limit.
  const double max_change = scenario.Robot(2).truck.max_acceleration * scenario.run.control_period;
  EXPECT_LE(std::abs(sent[3].v - sent[2].v), max_change + 1e-12);
  EXPECT_LT(sent[3].v, sent[2].v);
  EXPECT_TRUE(std::isfinite(sent[3].omega));
  ASSERT_TRUE(WaitFor([&] { return modes.messages().size() == 3; }));
  const auto changes = modes.messages();
  EXPECT_EQ("SB12C", changes[0].mode);
  EXPECT_EQ(1, changes[0].tick);
  EXPECT_EQ("AutonNavig", changes[1].mode);
  EXPECT_EQ(4, changes[1].tick);
  EXPECT_EQ("SB12C", changes[2].mode);
  EXPECT_EQ(5, changes[2].tick);
}

// docs/DESIGN.md "Live objects": a leader whose process stops beating is dropped — R3 leaves
// S13S23C for SB13C (another leader by the control graph), says why in its
// MODE, and takes R2 back when its heartbeat returns.
TEST(ControllerAgents, FollowerDropsALeaderWhoseHeartbeatStops) {
  const config::ScenarioConfig scenario = Paper();
  agents::Bus bus("memq://");
  agents::WallClock clock;
  // The heartbeats' silence is measured on a clock the test moves, so that
  // "0.5 s of silence" is 0.5 s whatever the machine's load.
  agents::SimulatedClock liveness_clock;
  liveness_clock.Advance(1000000);
  ControllerAgentParams params;
  params.wall_clock = &liveness_clock;
  params.teammate_lost_after = 0.3;
  FollowerController three(bus, clock, scenario, 3, {1, 2}, params);
  Collector<omniform_msgs::mode_t> modes(bus, clock, "R3.MODE");
  Collector<omniform_msgs::command_t> commands(bus, clock, "R3.CMD");
  bus.Start();
  three.Start();
  modes.Start();
  commands.Start();
  const auto beat = [&](int robot) {
    omniform_msgs::heartbeat_t h{};
    h.robot = robot;
    h.state = omniform_msgs::heartbeat_t::STATE_RUNNING;
    bus.Publish("R" + std::to_string(robot) + ".HEARTBEAT", h);
  };
  int64_t tick = 0;
  const auto frame = [&] {
    ++tick;
    bus.Publish("R3.LEADER_ESTIMATE", Estimate(3, 1, tick, 1.0, 2.6));
    bus.Publish("R3.LEADER_ESTIMATE", Estimate(3, 2, tick, 1.0, -2.6));
    omniform_msgs::detections_t d{};
    d.robot = 3;
    d.tick = tick;
    d.utime = tick * 50000;
    bus.Publish("R3.DETECTIONS", d);
    ASSERT_TRUE(WaitFor([&] { return commands.messages().size() == static_cast<size_t>(tick); }));
  };
  beat(1);
  beat(2);
  frame();
  ASSERT_TRUE(WaitFor([&] { return modes.messages().size() == 1; }));
  EXPECT_EQ("S13S23C", modes.messages()[0].mode);
  // R1 keeps beating, R2 falls silent for 0.5 s (> 0.3 s).
  for (int i = 1; i <= 5; ++i) {
    liveness_clock.Advance(1000000 + i * 100000);
    beat(1);
  }
  frame();
  ASSERT_TRUE(WaitFor([&] { return modes.messages().size() == 2; }));
  EXPECT_EQ("SB13C", modes.messages()[1].mode);
  EXPECT_NE(std::string::npos, modes.messages()[1].guard.find("R2 lost (no heartbeat)")) << modes.messages()[1].guard;
  // One transition, not a re-entry per evaluation round.
  EXPECT_EQ(0u, modes.messages()[1].guard.rfind("leader_lost_to_SBC: ", 0)) << modes.messages()[1].guard;
  EXPECT_EQ(1u, three.leaders_lost());
  // R2 is back; the formation's dwell time passes, and SSC returns.
  for (int i = 1; i <= 30 && modes.messages().size() < 3; ++i) {
    liveness_clock.Advance(1500000 + i * 50000);
    beat(1);
    beat(2);
    frame();
  }
  ASSERT_EQ(3u, modes.messages().size());
  EXPECT_EQ("S13S23C", modes.messages()[2].mode);
}

TEST(ControllerAgents, LeaderFollowsItsReferenceOnItsOwnFrames) {
  const config::ScenarioConfig scenario = Paper();
  agents::Bus bus("memq://");
  agents::WallClock clock;
  LeaderController leader(bus, clock, scenario);
  Collector<omniform_msgs::command_t> commands(bus, clock, "R1.CMD");
  bus.Start();
  leader.Start();
  commands.Start();
  for (int64_t tick = 1; tick <= 40; ++tick) {
    omniform_msgs::detections_t d{};
    d.robot = 1;
    d.tick = tick;
    d.utime = tick * 50000;
    bus.Publish("R1.DETECTIONS", d);
  }
  ASSERT_TRUE(WaitFor([&] { return commands.messages().size() == 40; }));
  // The config's first segment is a line at 0.3 m/s; the truck accelerates at most 1 m/s².
  EXPECT_NEAR(0.3, commands.messages().back().v, 1e-9);
  EXPECT_NEAR(0.0, commands.messages().back().omega, 1e-9);
  EXPECT_LE(commands.messages()[0].v, scenario.Robot(1).truck.max_acceleration * 0.05 + 1e-12);
  EXPECT_TRUE(commands.messages()[0].saturated);
}

TEST(ControllerAgents, CoordinatorPublishesTheFormationAndItsChanges) {
  config::ScenarioConfig scenario = Paper();
  scenario.formations.on_obstacle = "in_line";  // the §VI-B.3 passage behaviour
  agents::Bus bus("memq://");
  agents::WallClock clock;
  Coordinator coordinator(bus, clock, scenario);
  Collector<omniform_msgs::formation_t> formations(bus, clock, "TEAM.FORMATION");
  bus.Start();
  formations.Start();
  coordinator.Start();
  ASSERT_TRUE(WaitFor([&] { return !formations.messages().empty(); }));
  EXPECT_EQ("triangle", formations.messages()[0].shape);
  EXPECT_EQ(3, formations.messages()[0].num_edges);
  omniform_msgs::obstacle_t ahead{};
  ahead.robot = 1;
  ahead.tick = 10;
  ahead.utime = 500000;
  ahead.valid = true;
  ahead.distance = 0.8;
  ahead.direction = 0.1;
  bus.Publish("R1.OBSTACLE", ahead);
  ASSERT_TRUE(WaitFor([&] { return formations.messages().back().shape == "in_line"; }));
  EXPECT_EQ(1, formations.messages().back().seq);
  EXPECT_NEAR(kPi, formations.messages().back().edges[0].desired_psi, 1e-12);
}

// The once-a-second repeat of the formation is on the same tick whichever
// comes first on the coordinator's thread, the run's clock reaching the
// second or R1's obstacle reading of that tick (a lockstep run is the same
// run on any thread pool): run A lets the clock reach 1 s before frame 20's
// reading, run B after. The ticks of the repeats are the same, 20 and 40.
std::vector<int64_t> FormationTicks(bool clock_first) {
  config::ScenarioConfig scenario = Paper();
  agents::Bus bus("memq://");
  agents::SimulatedClock clock;
  bus.DriveClock(&clock);
  Coordinator coordinator(bus, clock, scenario);
  std::atomic<int> decided{0};
  coordinator.OnDecided([&](int64_t) { ++decided; });
  Collector<omniform_msgs::formation_t> formations(bus, clock, "TEAM.FORMATION");
  bus.Start();
  formations.Start();
  coordinator.Start();
  const auto advance = [&](int64_t tick) { omniform::testing::PublishClock(bus, tick * 50000, tick); };
  const auto reading = [&](int64_t tick) {
    omniform_msgs::obstacle_t none{};
    none.robot = 1;
    none.tick = tick;
    none.utime = tick * 50000;
    none.valid = false;
    bus.Publish("R1.OBSTACLE", none);
    EXPECT_TRUE(WaitFor([&] { return decided.load() == tick + 1; })) << "tick " << tick;
  };
  for (int64_t tick = 0; tick <= 45; ++tick) {
    const bool on_the_second = tick % 20 == 0 && tick > 0;
    if (on_the_second && !clock_first) {
      reading(tick);
      advance(tick);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the timer's turn
      continue;
    }
    advance(tick);
    if (on_the_second) std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the timer's turn first
    reading(tick);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  coordinator.Stop();
  formations.Stop();
  bus.Stop();
  std::vector<int64_t> ticks;
  for (const auto& f : formations.messages()) ticks.push_back(f.tick);
  return ticks;
}

TEST(ControllerAgents, TheFormationIsRepeatedOnTheSameTickWhicheverComesFirst) {
  const std::vector<int64_t> clock_first = FormationTicks(true);
  const std::vector<int64_t> reading_first = FormationTicks(false);
  EXPECT_EQ(clock_first, reading_first);
  EXPECT_EQ(std::count(reading_first.begin(), reading_first.end(), 20), 1);
  EXPECT_EQ(std::count(reading_first.begin(), reading_first.end(), 40), 1);
}

// A formation decided on frame k is in force from frame k + 1 on, never for
// frame k itself, whether it arrives before frame k's inputs or after: three
// followers get the same frames; one a switch to in_line decided on frame 5,
// one decided on frame 4, one none. Their commands say which shape each used.
TEST(ControllerAgents, AFormationIsInForceFromTheFrameAfterItsDecision) {
  const config::ScenarioConfig scenario = Paper();
  struct Follower {
    agents::Bus bus{"memq://"};
    agents::WallClock clock;
    std::unique_ptr<FollowerController> controller;
    std::unique_ptr<Collector<omniform_msgs::command_t>> commands;
  };
  std::vector<std::unique_ptr<Follower>> followers;
  for (int i = 0; i < 3; ++i) {
    auto f = std::make_unique<Follower>();
    f->controller = std::make_unique<FollowerController>(f->bus, f->clock, scenario, 2, std::set<int>{1});
    f->commands = std::make_unique<Collector<omniform_msgs::command_t>>(f->bus, f->clock, "R2.CMD");
    f->bus.Start();
    f->controller->Start();
    f->commands->Start();
    followers.push_back(std::move(f));
  }
  const auto frame = [&](Follower& f, int64_t tick) {
    omniform_msgs::detections_t d{};
    d.robot = 2;
    d.tick = tick;
    d.utime = tick * 50000;
    f.bus.Publish("R2.DETECTIONS", d);
    // Leader straight ahead, 1.0 m from R2's reference point P_2 (d ahead of
    // its centre): in line, R2 is exactly in its slot (no turn, and no ramp
    // of the desired values after the switch: follower_control.h); in the
    // triangle it should be 30° off to the left (a turn).
    f.bus.Publish("R2.LEADER_ESTIMATE", Estimate(2, 1, tick, 1.0 + scenario.gains.d, 0.0));
  };
  const auto switch_to_in_line = [&](Follower& f, int64_t decided_on) {
    f.bus.Publish(messages::kTeamFormationChannel, FormationMessage(scenario, "in_line", 1, decided_on, 0));
  };
  for (int64_t tick = 3; tick <= 6; ++tick) {
    if (tick == 5) switch_to_in_line(*followers[0], 5);  // before frame 5's inputs
    if (tick == 4) frame(*followers[1], tick);
    if (tick == 5) switch_to_in_line(*followers[1], 4);  // after frame 4 was answered
    for (int i = 0; i < 3; ++i) {
      if (!(i == 1 && tick == 4)) frame(*followers[static_cast<size_t>(i)], tick);
    }
    for (auto& f : followers) {
      ASSERT_TRUE(WaitFor([&] { return f->commands->messages().size() == static_cast<size_t>(tick - 2); }));
    }
  }
  // The turn rate: v starts limited by the acceleration bound in every case.
  const auto v = [&](int follower, int64_t tick) {
    for (const auto& c : followers[static_cast<size_t>(follower)]->commands->messages()) {
      if (c.tick == tick) return c.omega;
    }
    return std::nan("");
  };
  // Decided on 5: frame 5 still in the triangle (as the one never switched), frame 6 in line.
  EXPECT_EQ(v(2, 5), v(0, 5));
  EXPECT_NE(v(2, 6), v(0, 6));
  // Decided on 4 (arriving after frame 4): in line from frame 5.
  EXPECT_EQ(v(2, 4), v(1, 4));
  EXPECT_NE(v(2, 5), v(1, 5));
  EXPECT_EQ(v(0, 6), v(1, 6));  // both in line, same inputs
  for (auto& f : followers) {
    f->controller->Stop();
    f->commands->Stop();
    f->bus.Stop();
  }
}

// Robot 1 answers a frame with an obstacle reading only once the coordinator
// has decided on it (a switch is then on the bus before robot 1's command,
// before the simulator can step); a rejected frame, which has no obstacle
// reading for the coordinator to decide on, is answered at once.
TEST(ControllerAgents, LeaderWaitsForTheCoordinatorsDecisionOnItsFrame) {
  const config::ScenarioConfig scenario = Paper();
  agents::Bus bus("memq://");
  agents::WallClock clock;
  ControllerAgentParams params;
  params.use_obstacles = true;
  LeaderController leader(bus, clock, scenario, params);
  leader.AwaitCoordinator();
  Collector<omniform_msgs::command_t> commands(bus, clock, "R1.CMD");
  bus.Start();
  leader.Start();
  commands.Start();
  const auto frame = [&](int64_t tick, bool rejected) {
    omniform_msgs::detections_t d{};
    d.robot = 1;
    d.tick = tick;
    d.utime = tick * 50000;
    d.frame_rejected = rejected;
    bus.Publish("R1.DETECTIONS", d);
    if (rejected) return;
    omniform_msgs::obstacle_t o{};
    o.robot = 1;
    o.tick = tick;
    o.utime = d.utime;
    bus.Publish("R1.OBSTACLE", o);
  };
  frame(1, false);
  // The bus posts a message straight into each subscriber's mailbox, which
  // runs in order: once a marker posted after frame 1 has run on the leader,
  // the leader has taken the frame; once one has run on the collector after
  // that, any command the leader sent for it has been collected.
  const auto drained = [](agents::LiveObject& object) {
    auto done = std::make_shared<std::atomic<bool>>(false);
    object.Post([done] { done->store(true); });
    return WaitFor([&] { return done->load(); });
  };
  ASSERT_TRUE(drained(leader));
  ASSERT_TRUE(drained(commands));
  EXPECT_TRUE(commands.messages().empty()) << "answered before the coordinator decided";
  leader.CoordinatorDecided(1);
  ASSERT_TRUE(WaitFor([&] { return commands.messages().size() == 1; }));
  EXPECT_EQ(1, commands.messages()[0].tick);
  frame(2, true);
  ASSERT_TRUE(WaitFor([&] { return commands.messages().size() == 2; }));
  EXPECT_EQ(2, commands.messages()[1].tick);
  leader.Stop();
  commands.Stop();
  bus.Stop();
}

// estimators.controller_input: team_localizer — the estimates come from
// robot 1's node (ControllerAgentParams::estimate_source): the follower
// waits for them while that node beats, and answers without them (its
// leaders lost for the mode logic) once its heartbeat is lost, instead of
// hanging on a frame whose estimates will never come.
TEST(ControllerAgents, FollowerDoesNotWaitForTheEstimatesOfALostEstimateSource) {
  const config::ScenarioConfig scenario = Paper();
  agents::Bus bus("memq://");
  agents::WallClock clock;
  agents::SimulatedClock liveness_clock;
  liveness_clock.Advance(1000000);
  ControllerAgentParams params;
  params.wall_clock = &liveness_clock;
  params.teammate_lost_after = 0.3;
  params.estimate_source = 1;
  FollowerController two(bus, clock, scenario, 2, {1}, params);
  Collector<omniform_msgs::command_t> commands(bus, clock, "R2.CMD");
  Collector<omniform_msgs::mode_t> modes(bus, clock, "R2.MODE");
  bus.Start();
  two.Start();
  commands.Start();
  modes.Start();
  omniform_msgs::heartbeat_t h{};
  h.robot = 1;
  h.state = omniform_msgs::heartbeat_t::STATE_RUNNING;
  bus.Publish("R1.HEARTBEAT", h);
  const auto detections = [&](int64_t tick) {
    omniform_msgs::detections_t d{};
    d.robot = 2;
    d.tick = tick;
    d.utime = tick * 50000;
    bus.Publish("R2.DETECTIONS", d);
  };
  // Frame 1: detections first, the estimate later: one answer, in formation
  // (had it not waited, the first mode would be AutonNavig).
  detections(1);
  omniform_msgs::leader_estimate_t e = Estimate(2, 1, 1, 1.0, kPi - 0.5);
  e.leader_v = NAN;  // the team localizer's: no velocity
  e.leader_omega = NAN;
  bus.Publish("R2.LEADER_ESTIMATE", e);
  ASSERT_TRUE(WaitFor([&] { return commands.messages().size() == 1; }));
  ASSERT_TRUE(WaitFor([&] { return modes.messages().size() == 1; }));
  EXPECT_EQ("SB12C", modes.messages()[0].mode);
  EXPECT_EQ(1, commands.messages()[0].tick);
  // Robot 1's node falls silent for 0.5 s (> 0.3 s): frame 2 has no estimate
  // and is answered anyway, its leader lost.
  liveness_clock.Advance(1500000);  // the time, not a step
  detections(2);
  ASSERT_TRUE(WaitFor([&] { return commands.messages().size() == 2; }));
  EXPECT_EQ(2, commands.messages()[1].tick);
  EXPECT_TRUE(std::isfinite(commands.messages()[1].v));
  ASSERT_TRUE(WaitFor([&] { return modes.messages().size() == 2; }));
  EXPECT_EQ("AutonNavig", modes.messages()[1].mode);
}

}  // namespace
}  // namespace omniform::formation
