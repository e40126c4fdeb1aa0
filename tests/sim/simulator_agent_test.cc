// The simulator agent's time modes and faults, with fake nodes over memq://.
#include "omniform/sim/simulator_agent.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <chrono>
#include <cstdio>
#include <thread>
#include <map>
#include <mutex>

#include "agents/test_util.h"
#include "omniform/sim/omni_renderer.h"

namespace omniform::sim {
namespace {

using omniform::testing::WaitFor;

config::ScenarioConfig Scenario(int robots, config::TimeMode mode, double duration) {
  config::ScenarioConfig scenario;
  scenario.run.physics_step = 0.002;
  scenario.run.control_period = 0.05;
  scenario.run.duration = duration;
  scenario.run.time_mode = mode;
  scenario.run.lockstep_deadline = 2.0;
  for (int i = 1; i <= robots; ++i) {
    config::RobotConfig robot;
    robot.id = i;
    robot.start = {0.0, 1.0 * i, 0.0};
    scenario.robots.push_back(robot);
  }
  return scenario;
}

// Answers every tick's POSE_TRUTH with a constant command stamped with the tick,
// and remembers the truth it saw.
class FakeNode final : public agents::LiveObject {
 public:
  FakeNode(agents::Bus& bus, agents::Clock& clock, int robot, double v, bool answers = true)
      : LiveObject("fake_node_" + std::to_string(robot), bus, clock), robot_(robot), v_(v) {
    Subscribe<omniform_msgs::pose_truth_t>(messages::RobotChannel(robot, messages::kPoseTruth),
                                           [this, answers](const omniform_msgs::pose_truth_t& truth) {
                                             {
                                               std::lock_guard lock(mutex_);
                                               truths_[truth.tick] = truth;
                                             }
                                             if (!answers) return;
                                             omniform_msgs::command_t command{};
                                             command.robot = robot_;
                                             command.tick = truth.tick;
                                             command.seq = truth.tick;
                                             command.v = v_;
                                             Publish(messages::RobotChannel(robot_, messages::kCommand), command);
                                           });
  }
  ~FakeNode() override { Stop(); }
  std::map<int64_t, omniform_msgs::pose_truth_t> truths() {
    std::lock_guard lock(mutex_);
    return truths_;
  }

 private:
  int robot_;
  double v_;
  std::mutex mutex_;
  std::map<int64_t, omniform_msgs::pose_truth_t> truths_;
};

struct RunResult {
  SimulatorStats stats;
  std::vector<std::map<int64_t, omniform_msgs::pose_truth_t>> truths;
  std::map<std::pair<int, int64_t>, std::vector<uint8_t>> frames;  // (robot, tick) -> data, when recorded
};

// Keeps every R<i>.IMAGE it receives, by (robot, tick): its first
// frame.size bytes. frame.size, not data.size(), is the frame's length: the
// bus decodes into pooled messages and the generated LCM decoder leaves
// `data` untouched when size is 0, so a dropped (empty) frame can arrive
// with a previous frame's bytes still in `data`.
class FrameRecorder final : public agents::LiveObject {
 public:
  FrameRecorder(agents::Bus& bus, agents::Clock& clock, int robots) : LiveObject("frame_recorder", bus, clock) {
    for (int r = 1; r <= robots; ++r) {
      Subscribe<omniform_msgs::frame_t>(
          messages::RobotChannel(r, messages::kImage), [this](const omniform_msgs::frame_t& frame) {
            const size_t size = std::min(frame.data.size(), static_cast<size_t>(std::max(frame.size, 0)));
            std::lock_guard lock(mutex_);
            frames_[{frame.robot, frame.tick}].assign(frame.data.begin(),
                                                      frame.data.begin() + static_cast<std::ptrdiff_t>(size));
          });
    }
  }
  ~FrameRecorder() override { Stop(); }
  std::map<std::pair<int, int64_t>, std::vector<uint8_t>> frames() {
    std::lock_guard lock(mutex_);
    return frames_;
  }

 private:
  std::mutex mutex_;
  std::map<std::pair<int, int64_t>, std::vector<uint8_t>> frames_;
};

RunResult RunScenario(const config::ScenarioConfig& scenario, std::vector<bool> answers, double timeout_s = 60,
                      FrameRenderer renderer = nullptr, SimulatorOptions options = {},
                      bool record_frames = false) {
  agents::Bus bus("memq://");
  agents::WallClock clock;
  std::vector<std::unique_ptr<FakeNode>> nodes;
  for (size_t i = 0; i < scenario.robots.size(); ++i) {
    nodes.push_back(std::make_unique<FakeNode>(bus, clock, static_cast<int>(i + 1), 0.4, answers[i]));
  }
  std::atomic<bool> done{false};
  FrameRecorder recorder(bus, clock, static_cast<int>(scenario.robots.size()));
  SimulatorAgent simulator(bus, clock, scenario, std::move(renderer), [&] { done = true; }, options);
  bus.Start();
  if (record_frames) recorder.Start();
  for (auto& node : nodes) node->Start();
  simulator.Start();
  EXPECT_TRUE(WaitFor([&] { return done.load(); }, timeout_s));
  // Let every node see the last tick and answer it (a node that is not
  // waited for may lag behind on a loaded machine).
  const int64_t last_tick = simulator.stats().ticks;
  for (auto& node : nodes) {
    EXPECT_TRUE(WaitFor([&] { return node->truths().count(last_tick) == 1; }, timeout_s));
  }
  if (record_frames) {  // every frame rendered (ticks 0 .. last − 1) and not withheld
    const SimulatorStats stats = simulator.stats();
    size_t expected = static_cast<size_t>(stats.ticks) * scenario.robots.size();
    for (uint64_t w : stats.withheld_frames) expected -= static_cast<size_t>(w);
    EXPECT_TRUE(WaitFor([&] { return recorder.frames().size() >= expected; }, timeout_s));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  simulator.Stop();
  RunResult run;
  run.stats = simulator.stats();
  recorder.Stop();
  run.frames = recorder.frames();
  for (auto& node : nodes) {
    node->Stop();
    run.truths.push_back(node->truths());
  }
  bus.Stop();
  return run;
}

TEST(SimulatorAgent, LockstepStepsOnEveryCommandAndIsDeterministic) {
  const config::ScenarioConfig scenario = Scenario(3, config::TimeMode::kLockstep, 2.0);
  const RunResult a = RunScenario(scenario, {true, true, true});
  const RunResult b = RunScenario(scenario, {true, true, true});
  EXPECT_EQ(40, a.stats.ticks);
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(0u, a.stats.missed_commands[static_cast<size_t>(r)]);
    ASSERT_EQ(41u, a.truths[static_cast<size_t>(r)].size());  // ticks 0..40
    const auto& last = a.truths[static_cast<size_t>(r)].at(40);
    EXPECT_EQ(2000000, last.utime);
    // 0.4 m/s for 2 s behind a 0.15 s lag (one tick late: the first command
    // acts from tick 1): about 0.8 − 0.05·0.4 − 0.15·0.4 m.
    EXPECT_NEAR(0.72, last.x, 0.03);
    EXPECT_EQ(last.x, b.truths[static_cast<size_t>(r)].at(40).x);  // to the bit
    EXPECT_EQ(last.theta, b.truths[static_cast<size_t>(r)].at(40).theta);
  }
}

TEST(SimulatorAgent, ASilentRobotIsCountedAtTheDeadlineAndStops) {
  config::ScenarioConfig scenario = Scenario(2, config::TimeMode::kLockstep, 0.5);
  scenario.run.lockstep_deadline = 0.25;  // long enough that the answering robot is never late
  const RunResult run = RunScenario(scenario, {true, false});
  EXPECT_EQ(10, run.stats.ticks);
  EXPECT_EQ(0u, run.stats.missed_commands[0]);
  EXPECT_EQ(10u, run.stats.missed_commands[1]);
  EXPECT_EQ(0.0, run.truths[1].at(10).x);  // never commanded: never moved
  EXPECT_GT(run.truths[0].at(10).x, 0.05);
}

TEST(SimulatorAgent, RestrainedTruckHoldsStillForItsInterval) {
  config::ScenarioConfig scenario = Scenario(2, config::TimeMode::kLockstep, 3.0);
  config::FaultConfig restrain;
  restrain.type = config::FaultType::kRestrain;
  restrain.robot = 2;
  restrain.start = 1.0;
  restrain.end = 2.0;
  scenario.faults.push_back(restrain);
  const RunResult run = RunScenario(scenario, {true, true});
  const auto& truth = run.truths[1];
  // Held from the step that starts at t = 1.0 s (tick 20) to the one that starts at 2.0 s.
  EXPECT_EQ(truth.at(21).x, truth.at(40).x);
  EXPECT_GT(truth.at(20).x, truth.at(10).x);
  EXPECT_GT(truth.at(60).x, truth.at(41).x);
  EXPECT_GT(run.truths[0].at(40).x, run.truths[0].at(21).x);  // the other one drove on
}

TEST(SimulatorAgent, KilledLinkIgnoresCommandsAndIsNotWaitedFor) {
  config::ScenarioConfig scenario = Scenario(2, config::TimeMode::kLockstep, 1.0);
  config::FaultConfig kill;
  kill.type = config::FaultType::kKillLink;
  kill.robot = 1;
  kill.start = 0.0;
  kill.end = 10.0;
  scenario.faults.push_back(kill);
  const RunResult run = RunScenario(scenario, {true, true});
  EXPECT_EQ(20, run.stats.ticks);
  EXPECT_EQ(21u, run.stats.dropped_commands[0]);  // ticks 0..20 answered, all ignored
  EXPECT_EQ(0.0, run.truths[0].at(20).x);
  EXPECT_EQ(0u, run.stats.missed_commands[0]);
}

TEST(SimulatorAgent, PoseTruthSaysWhatWasDoneToEachFrame) {
  // Robot 2's link is killed for t in [0.5, 1): no frame, FRAME_NONE; robot
  // 1's frames are whatever the renderer says (snow on odd ticks here).
  config::ScenarioConfig scenario = Scenario(2, config::TimeMode::kLockstep, 1.5);
  config::FaultConfig kill;
  kill.type = config::FaultType::kKillLink;
  kill.robot = 2;
  kill.start = 0.5;
  kill.end = 1.0;
  scenario.faults.push_back(kill);
  const FrameRenderer renderer = [](int, const SimWorld& world, omniform_msgs::frame_t* frame) -> int8_t {
    frame->width = 2;
    frame->height = 1;
    frame->size = 4;
    frame->data.assign(4, 128);
    const int64_t tick = world.steps() / 25;  // 25 physics steps per control period
    return tick % 2 == 1 ? omniform_msgs::pose_truth_t::FRAME_SNOW : omniform_msgs::pose_truth_t::FRAME_CLEAN;
  };
  const RunResult run = RunScenario(scenario, {true, true}, 60, renderer);
  ASSERT_EQ(30, run.stats.ticks);
  for (int64_t tick = 0; tick < 30; ++tick) {  // the last tick (30) ends the run: no frame
    SCOPED_TRACE(tick);
    const int expected = tick % 2 == 1 ? omniform_msgs::pose_truth_t::FRAME_SNOW : omniform_msgs::pose_truth_t::FRAME_CLEAN;
    const bool killed = tick >= 10 && tick < 20;
    EXPECT_EQ(expected, run.truths[0].at(tick).frame_corruption);
    EXPECT_EQ(killed ? omniform_msgs::pose_truth_t::FRAME_NONE : expected, run.truths[1].at(tick).frame_corruption);
  }
  EXPECT_EQ(+omniform_msgs::pose_truth_t::FRAME_NONE, run.truths[0].at(30).frame_corruption);
  EXPECT_EQ(10u, run.stats.withheld_frames[1]);
}

TEST(SimulatorAgent, FramesRenderedInParallelAreTheSerialOnesToTheByte) {
  // Three robots seeing each other, robot 2's frames dropped at random (the
  // draws must not depend on which thread renders what; robot 2 sends no
  // command, so that no other draw interleaves with them).
  config::ScenarioConfig scenario = Scenario(3, config::TimeMode::kLockstep, 0.5);
  scenario.run.seed = 11;
  config::FaultConfig drop;
  drop.type = config::FaultType::kDrop;
  drop.robot = 2;
  drop.start = 0.0;
  drop.end = 10.0;
  drop.probability = 0.5;
  scenario.faults.push_back(drop);
  std::map<std::pair<int, int64_t>, std::vector<uint8_t>> frames[2];
  std::vector<uint64_t> withheld[2];
  for (int threads : {1, 2}) {
    OmniRenderer renderer(scenario);
    const RunResult run = RunScenario(
        scenario, {true, false, true}, 120,
        [&renderer](int robot, const SimWorld& world, omniform_msgs::frame_t* frame) -> int8_t {
          return FrameCorruptionCode(renderer.Render(robot, world, world.steps(), frame).corruption);
        },
        SimulatorOptions{threads}, /*record_frames=*/true);
    ASSERT_EQ(10, run.stats.ticks);
    frames[threads - 1] = run.frames;
    withheld[threads - 1] = run.stats.withheld_frames;
  }
  EXPECT_EQ(withheld[0], withheld[1]);
  EXPECT_GT(withheld[0][1], 0u);
  // Every frame not withheld arrived: ticks 0..9 render (the last tick ends
  // the run), 3 robots, minus robot 2's withheld ones (the renderer drops
  // some too: those are published empty).
  EXPECT_EQ(30u - withheld[0][1], frames[0].size());
  ASSERT_EQ(frames[0].size(), frames[1].size());
  for (const auto& [key, data] : frames[0]) {
    ASSERT_EQ(1u, frames[1].count(key)) << "robot " << key.first << " tick " << key.second;
    EXPECT_TRUE(data == frames[1].at(key)) << "robot " << key.first << " tick " << key.second;
  }
}

// Real-time mode keeps pace with the wall clock over a run: 3 s simulated,
// each step's frame taking 12 ms to draw (a quarter of the period, as the
// renderer's frames do on the target machine), in 3 s of wall time ± 1 %.
// Scheduling each step a period after the previous one was published would
// take 3 s · 62/50 (ratio 1.24). A machine too loaded to keep up shows as
// overruns, each giving up its lateness once (RealtimePacer): the wall time
// less what they gave up must still be the simulated time; the plain ratio
// is judged only when there were none (and the overruns are reported).
TEST(SimulatorAgent, RealtimeKeepsPaceWithTheWallClock) {
  const config::ScenarioConfig scenario = Scenario(1, config::TimeMode::kRealtime, 3.0);
  const FrameRenderer slow_renderer = [](int, const SimWorld&, omniform_msgs::frame_t* frame) -> int8_t {
    std::this_thread::sleep_for(std::chrono::milliseconds(12));
    frame->width = 2;
    frame->height = 1;
    frame->size = 4;
    frame->data.assign(4, 128);
    return omniform_msgs::pose_truth_t::FRAME_CLEAN;
  };
  agents::Bus bus("memq://");
  agents::WallClock clock;
  FakeNode node(bus, clock, 1, 0.4);
  std::atomic<bool> done{false};
  std::atomic<int64_t> finished_ns{0};
  SimulatorAgent simulator(bus, clock, scenario, slow_renderer, [&] {
    finished_ns = std::chrono::steady_clock::now().time_since_epoch().count();
    done = true;
  });
  bus.Start();
  node.Start();
  const auto started = std::chrono::steady_clock::now();
  simulator.Start();
  ASSERT_TRUE(WaitFor([&] { return done.load(); }, 60));
  simulator.Stop();
  node.Stop();
  bus.Stop();
  const SimulatorStats stats = simulator.stats();
  ASSERT_EQ(60, stats.ticks);
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::time_point(std::chrono::steady_clock::duration(
                                        finished_ns.load())) - started).count();
  const double simulated_s = static_cast<double>(stats.ticks) * scenario.run.control_period;
  const double ratio = wall_s / simulated_s;
  std::printf("[ figures  ] realtime: %.3f s wall for %.3f s simulated (ratio %.4f), %llu overruns giving up %.3f s, "
              "latest step %.1f ms late\n",
              wall_s, simulated_s, ratio, static_cast<unsigned long long>(stats.realtime_overruns),
              stats.realtime_dropped_lateness_s, 1e3 * stats.realtime_max_lateness_s);
  EXPECT_NEAR((wall_s - stats.realtime_dropped_lateness_s) / simulated_s, 1.0, 0.01)
      << stats.realtime_overruns << " overruns gave up " << stats.realtime_dropped_lateness_s << " s";
  if (stats.realtime_overruns == 0) {
    EXPECT_NEAR(ratio, 1.0, 0.01) << "wall / simulated";
  } else {
    // The machine could not keep up: the ratio is the load's, not the pacing's
    // (which the assertion above still checks).
    std::printf("[ figures  ] realtime: %llu steps a whole period late (an overloaded machine): ratio %.4f not judged\n",
                static_cast<unsigned long long>(stats.realtime_overruns), ratio);
  }
}

TEST(SimulatorAgent, FastModeRunsWithoutWaiting) {
  const config::ScenarioConfig scenario = Scenario(1, config::TimeMode::kFast, 5.0);
  agents::Bus bus("memq://");
  agents::WallClock clock;
  std::atomic<bool> done{false};
  SimulatorAgent simulator(bus, clock, scenario, nullptr, [&] { done = true; });
  bus.Start();
  simulator.Start();
  ASSERT_TRUE(WaitFor([&] { return done.load(); }, 30));
  simulator.Stop();
  EXPECT_EQ(100, simulator.stats().ticks);
  EXPECT_TRUE(simulator.finished());
}

}  // namespace
}  // namespace omniform::sim
