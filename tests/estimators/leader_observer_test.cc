// LeaderObserver (§V-A agent) over memq://: synthetic detections and
// commands from exact kinematics in, leader_estimate_t out. Wiring: values
// equal the core fed directly, tick/utime carried, one message per leader
// per frame; a vanished leader and a stalled stream go PREDICTING then LOST;
// stale, reordered, foreign and malformed input is dropped and the agent goes on.
#include "omniform/estimators/leader_observer.h"

#include <gtest/gtest.h>

#include <chrono>

#include <thread>

#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "estimators/agent_test_util.h"
#include "omniform/controllers/car_like_model.h"

namespace omniform::estimators {
namespace {

using omniform_msgs::command_t;
using omniform_msgs::detection_t;
using omniform_msgs::detections_t;
using omniform_msgs::leader_estimate_t;
using testing::Collector;
using testing::Detection;
using testing::ExactStep;
using testing::FollowerLaw;
using testing::Frame;
using testing::Pose;
using testing::PublishClock;
using testing::RangeBearingOf;

// Copies of the generated constants (lcm-gen's static members have no
// out-of-class definition, so gtest may not bind references to them).
constexpr int8_t kTracking = leader_estimate_t::STATUS_TRACKING;
constexpr int8_t kPredicting = leader_estimate_t::STATUS_PREDICTING;
constexpr int8_t kLost = leader_estimate_t::STATUS_LOST;

constexpr int64_t kPeriodUs = 50000;  // ΔT = 50 ms
constexpr double kLeaderSpeed = 0.4;  // the paper's circle: 0.4 m/s, radius 1.05 m
constexpr double kLeaderTurnRate = 0.4 / 1.05;
constexpr double kBearingSigma = 0.75 * kPi / 180;
constexpr double kRangeSigmaFraction = 0.04;

// One follower's observer on a simulated run clock driven by SIM.CLOCK.
struct ObserverRun {
  agents::Bus bus{"memq://"};
  agents::SimulatedClock clock;
  std::unique_ptr<Collector<leader_estimate_t>> estimates;
  std::unique_ptr<LeaderObserver> observer;

  explicit ObserverRun(const LeaderObserverParams& params) {
    bus.DriveClock(&clock);
    estimates = std::make_unique<Collector<leader_estimate_t>>(
        bus, messages::RobotChannel(params.follower, messages::kLeaderEstimate));
    observer = std::make_unique<LeaderObserver>(bus, clock, params);
    bus.Start();
    observer->Start();
  }
  ~ObserverRun() {
    observer->Stop();
    bus.Stop();
  }
  void Command(int robot, int64_t tick, int64_t utime, double v, double omega) {
    command_t c{};
    c.utime = utime;
    c.robot = robot;
    c.tick = tick;
    c.seq = tick;
    c.v = v;
    c.omega = omega;
    bus.Publish(messages::RobotChannel(robot, messages::kCommand), c);
  }
  // Publishes the frame and waits until `count` estimates have come in total.
  bool FrameAndWait(const detections_t& frame, size_t count) {
    bus.Publish(messages::RobotChannel(frame.robot, messages::kDetections), frame);
    return estimates->WaitForCount(count);
  }
};

detection_t NoisyDetection(int teammate, const Pose& observer, const Pose& target, std::mt19937& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  double range = 0, bearing = 0;
  RangeBearingOf(observer, target, &range, &bearing);
  const double range_sigma = kRangeSigmaFraction * range;
  return Detection(teammate, range + range_sigma * normal(rng), WrapAngle(bearing + kBearingSigma * normal(rng)),
                   range_sigma, kBearingSigma);
}

// The message is well formed: the named fields are the state, the covariance
// is 5 × 5, symmetric and finite.
void ExpectWellFormed(const leader_estimate_t& e) {
  ASSERT_EQ(e.state_size, LeaderEkf::kStateSize);
  ASSERT_EQ(e.state.size(), 5u);
  ASSERT_EQ(e.covariance.size(), 5u);
  EXPECT_EQ(e.state[0], e.rho);
  EXPECT_EQ(e.state[1], e.beta);
  EXPECT_EQ(e.state[2], e.relative_heading);
  EXPECT_EQ(e.state[3], e.leader_v);
  EXPECT_EQ(e.state[4], e.leader_omega);
  for (size_t r = 0; r < 5; ++r) {
    ASSERT_EQ(e.covariance[r].size(), 5u);
    EXPECT_TRUE(std::isfinite(e.state[r]));
    for (size_t c = 0; c < 5; ++c) {
      EXPECT_TRUE(std::isfinite(e.covariance[r][c]));
      EXPECT_EQ(e.covariance[r][c], e.covariance[c][r]);
    }
  }
}

// The paper's circle (leader 1), follower 2 under FollowerLaw: drives the
// agent frame by frame in lockstep (frame k, its estimate, then CMD k).
struct CircleDrive {
  Pose leader{1.05, 0.0, kPi / 2};
  Pose follower{1.05 + 0.3, -0.75, kPi / 2 - 0.3};
  std::mt19937 rng{42};
  int64_t tick = 0;
  double v = 0, omega = 0;  // the command in force

  int64_t utime() const { return tick * kPeriodUs; }
  detections_t NextFrame(bool leader_seen) {
    std::vector<detection_t> seen;
    if (leader_seen) seen.push_back(NoisyDetection(1, follower, leader, rng));
    return Frame(2, tick, utime(), seen);
  }
  void Answer(ObserverRun& run) {
    std::tie(v, omega) = FollowerLaw(leader, kLeaderSpeed, kLeaderTurnRate, follower);
    run.Command(2, tick, utime(), v, omega);
    leader = ExactStep(leader, kLeaderSpeed, kLeaderTurnRate, 0.05);
    follower = ExactStep(follower, v, omega, 0.05);
    ++tick;
  }
};

TEST(LeaderObserver, EqualsTheCoreAndConvergesOnThePapersCircle) {
  LeaderObserverParams params;  // follower 2, leader 1
  ObserverRun run(params);
  CircleDrive drive;
  LeaderEkf reference;  // the core fed the same measurements and commands directly
  FollowerCommand previous{};
  double speed_error = 0, turn_error = 0, worst_difference = 0;
  int samples = 0;
  for (int k = 0; k <= 600; ++k) {  // 30 s
    PublishClock(run.bus, drive.utime(), drive.tick);
    detections_t frame = drive.NextFrame(true);
    // A second teammate in view must not be taken for the leader, nor a
    // poorer second blob of the leader's colour (a reflection, say).
    const detection_t leader_seen = frame.detections[0];
    frame.detections = {Detection(1, 2.0, -1.0, 0.05, 0.02, 0.2f), Detection(3, 0.3, 1.0, 0.01, 0.01), leader_seen};
    frame.num_detections = 3;
    ASSERT_TRUE(run.FrameAndWait(frame, static_cast<size_t>(k + 1))) << "no estimate for frame " << k;
    const RangeBearing measured{leader_seen.range, leader_seen.bearing, leader_seen.range_sigma,
                                leader_seen.bearing_sigma};
    reference.Step(k == 0 ? 0.0 : static_cast<double>(kPeriodUs) * 1e-6, previous, &measured);
    const leader_estimate_t e = run.estimates->Messages().back();
    ExpectWellFormed(e);
    EXPECT_EQ(e.tick, drive.tick);
    EXPECT_EQ(e.utime, drive.utime());
    EXPECT_EQ(e.robot, 2);
    EXPECT_EQ(e.leader, 1);
    EXPECT_EQ(e.status, kTracking) << "frame " << k;
    for (int c = 0; c < 5; ++c) {
      worst_difference =
          std::max(worst_difference, std::abs(e.state[static_cast<size_t>(c)] - reference.mean()(c)));
    }
    if (k * 0.05 >= 5.0) {
      speed_error += std::abs(e.leader_v - kLeaderSpeed) / kLeaderSpeed;
      turn_error += std::abs(e.leader_omega - kLeaderTurnRate) / kLeaderTurnRate;
      ++samples;
    }
    drive.Answer(run);
    previous = {drive.v, drive.omega};
  }
  speed_error /= samples;
  turn_error /= samples;
  std::printf("agent on the circle: mean |v err| %.2f %%, |omega err| %.2f %%, max |agent - core| %.2e\n",
              100 * speed_error, 100 * turn_error, worst_difference);
  // Same arithmetic as the core fed directly (the command of tick k over
  // [t_k, t_k+1]): only rounding may differ.
  EXPECT_LT(worst_difference, 1e-12);
  EXPECT_LE(speed_error, 0.05);  // the bound
  EXPECT_LE(turn_error, 0.05);
  EXPECT_EQ(run.observer->stats().frames, 601u);
  EXPECT_EQ(run.observer->handler_errors(), 0u);
}

TEST(LeaderObserver, PublishesOneEstimatePerLeaderPerFrame) {
  // Follower 3 keeps constraints with 1 and 2 (SSC). Leader 1 drives the
  // paper's circle, leader 2 a concentric one 0.5 m further out at the same
  // turn rate (so both have constant velocities); follower 3 follows leader 1.
  LeaderObserverParams params;
  params.follower = 3;
  params.leaders = {1, 2};
  ObserverRun run(params);
  constexpr double kOuterSpeed = kLeaderTurnRate * 1.55;
  Pose one{1.05, 0.0, kPi / 2}, two{1.55, 0.0, kPi / 2}, three{1.3, -0.8, kPi / 2};
  std::mt19937 rng(3);
  double v = 0, omega = 0;
  double error[2][2] = {{0, 0}, {0, 0}};
  int samples = 0;
  for (int64_t tick = 0; tick <= 400; ++tick) {
    const int64_t utime = tick * kPeriodUs;
    PublishClock(run.bus, utime, tick);
    // Listed leader 2 first: the agent matches by teammate, not by position.
    const detections_t frame =
        Frame(3, tick, utime, {NoisyDetection(2, three, two, rng), NoisyDetection(1, three, one, rng)});
    ASSERT_TRUE(run.FrameAndWait(frame, static_cast<size_t>(2 * (tick + 1))));
    const std::vector<leader_estimate_t> all = run.estimates->Messages();
    const leader_estimate_t& first = all[all.size() - 2];
    const leader_estimate_t& second = all[all.size() - 1];
    EXPECT_EQ(first.leader, 1);
    EXPECT_EQ(second.leader, 2);
    for (const leader_estimate_t* e : {&first, &second}) {
      EXPECT_EQ(e->robot, 3);
      EXPECT_EQ(e->tick, tick);
      EXPECT_EQ(e->utime, utime);
      ExpectWellFormed(*e);
    }
    if (tick >= 200) {  // after 10 s
      error[0][0] += std::abs(first.leader_v - kLeaderSpeed) / kLeaderSpeed;
      error[0][1] += std::abs(first.leader_omega - kLeaderTurnRate) / kLeaderTurnRate;
      error[1][0] += std::abs(second.leader_v - kOuterSpeed) / kOuterSpeed;
      error[1][1] += std::abs(second.leader_omega - kLeaderTurnRate) / kLeaderTurnRate;
      ++samples;
    }
    std::tie(v, omega) = FollowerLaw(one, kLeaderSpeed, kLeaderTurnRate, three);
    run.Command(3, tick, utime, v, omega);
    one = ExactStep(one, kLeaderSpeed, kLeaderTurnRate, 0.05);
    two = ExactStep(two, kOuterSpeed, kLeaderTurnRate, 0.05);
    three = ExactStep(three, v, omega, 0.05);
  }
  std::printf("two leaders: leader 1 |v err| %.2f %% |omega err| %.2f %%; leader 2 |v err| %.2f %% |omega err| %.2f %%\n",
              100 * error[0][0] / samples, 100 * error[0][1] / samples, 100 * error[1][0] / samples,
              100 * error[1][1] / samples);
  for (auto& leader : error) {
    EXPECT_LE(leader[0] / samples, 0.05);
    EXPECT_LE(leader[1] / samples, 0.05);
  }
}

// Runs the circle for `frames` frames with the leader seen.
void Converge(ObserverRun& run, CircleDrive& drive, int frames) {
  for (int k = 0; k < frames; ++k) {
    PublishClock(run.bus, drive.utime(), drive.tick);
    ASSERT_TRUE(run.FrameAndWait(drive.NextFrame(true), run.estimates->Count() + 1));
    drive.Answer(run);
  }
}

TEST(LeaderObserver, VanishedLeaderPredictsThenIsLostThenReinitializes) {
  ObserverRun run(LeaderObserverParams{});
  CircleDrive drive;
  Converge(run, drive, 200);
  const double lost_after = LeaderEkfParams{}.lost_after;
  double previous_variance = run.estimates->Messages().back().covariance[0][0];
  double previous_age = 0;
  bool saw_predicting = false, saw_lost = false;
  for (int k = 1; k <= 30; ++k) {  // 1.5 s of frames without the leader
    PublishClock(run.bus, drive.utime(), drive.tick);
    ASSERT_TRUE(run.FrameAndWait(drive.NextFrame(false), run.estimates->Count() + 1));
    const leader_estimate_t e = run.estimates->Messages().back();
    ExpectWellFormed(e);
    EXPECT_EQ(e.tick, drive.tick);
    EXPECT_NEAR(e.seconds_since_measurement, previous_age + 0.05, 1e-9);
    const int8_t expected = e.seconds_since_measurement <= lost_after + 1e-9 ? kPredicting
                                                                             : kLost;
    EXPECT_EQ(e.status, expected) << "frame " << k << " without the leader";
    EXPECT_GT(e.covariance[0][0], previous_variance) << "the range variance must grow";
    saw_predicting |= e.status == kPredicting;
    saw_lost |= e.status == kLost;
    previous_variance = e.covariance[0][0];
    previous_age = e.seconds_since_measurement;
    drive.Answer(run);
  }
  EXPECT_TRUE(saw_predicting);
  EXPECT_TRUE(saw_lost);
  // Back in view: re-initialized from the measurement, tracking again.
  PublishClock(run.bus, drive.utime(), drive.tick);
  ASSERT_TRUE(run.FrameAndWait(drive.NextFrame(true), run.estimates->Count() + 1));
  EXPECT_EQ(run.estimates->Messages().back().status, kTracking);
  EXPECT_EQ(run.estimates->Messages().back().seconds_since_measurement, 0.0);
}

TEST(LeaderObserver, StalledDetectionsArePredictedOnTheTimerThenLost) {
  LeaderObserverParams params;
  ObserverRun run(params);
  CircleDrive drive;
  Converge(run, drive, 100);
  const int64_t last_frame_utime = (drive.tick - 1) * kPeriodUs;
  const int64_t last_tick = drive.tick - 1;
  const int64_t stale_us = static_cast<int64_t>(std::llround(params.stale_input_age * 1e6));
  // Vision stops; the run's clock goes on (the simulator's ticks).
  for (int k = 1; k <= 30; ++k) {
    const int64_t now = last_frame_utime + k * kPeriodUs;
    PublishClock(run.bus, now, last_tick + k);
    if (now - last_frame_utime < stale_us) continue;  // not stale yet: nothing is published
    ASSERT_TRUE(run.estimates->WaitUntil([now](const std::vector<leader_estimate_t>& all) {
      return !all.empty() && all.back().utime == now;
    })) << "no stall prediction at " << now;
    const leader_estimate_t e = run.estimates->Messages().back();
    ExpectWellFormed(e);
    EXPECT_EQ(e.tick, last_tick) << "a prediction carries the tick of the last frame it derives from";
    EXPECT_NEAR(e.seconds_since_measurement, static_cast<double>(now - last_frame_utime) * 1e-6, 1e-9);
    EXPECT_EQ(e.status, e.seconds_since_measurement <= params.ekf.lost_after + 1e-9
                            ? kPredicting
                            : kLost)
        << "at " << k * 50 << " ms of stall";
  }
  EXPECT_GE(run.observer->stats().stall_predictions, 25u);
  EXPECT_EQ(run.estimates->Messages().back().status, kLost);
  // Vision resumes: a fresh frame is taken (even at the timer's own time) and tracks.
  const int64_t resume_tick = last_tick + 31;
  drive.tick = resume_tick;
  PublishClock(run.bus, drive.utime(), drive.tick);
  const detections_t frame = drive.NextFrame(true);
  run.bus.Publish("R2.DETECTIONS", frame);
  ASSERT_TRUE(run.estimates->WaitUntil([resume_tick](const std::vector<leader_estimate_t>& all) {
    return !all.empty() && all.back().tick == resume_tick;
  }));
  EXPECT_EQ(run.estimates->Messages().back().status, kTracking);
}

TEST(LeaderObserver, DropsStaleReorderedAndForeignInput) {
  LeaderObserverParams params;
  params.stall_period = 100.0;  // keep the stall timer out of this test: only the arrival checks act
  ObserverRun run(params);
  CircleDrive drive;
  Converge(run, drive, 40);
  const size_t published = run.estimates->Count();
  // A reordered frame (older than the last) and a duplicate of the last.
  run.bus.Publish("R2.DETECTIONS", Frame(2, drive.tick - 5, (drive.tick - 5) * kPeriodUs, {}));
  run.bus.Publish("R2.DETECTIONS", Frame(2, drive.tick - 1, (drive.tick - 1) * kPeriodUs, {}));
  // A frame for another robot on this channel, and a command of another robot.
  run.bus.Publish("R2.DETECTIONS", Frame(7, drive.tick, drive.utime(), {}));
  command_t foreign{};
  foreign.robot = 7;
  foreign.utime = drive.utime();
  foreign.v = 5.0;
  run.bus.Publish("R2.CMD", foreign);
  // A non-finite command.
  run.Command(2, drive.tick, drive.utime(), std::numeric_limits<double>::quiet_NaN(), 0.0);
  ASSERT_TRUE(testing::WaitFor([&] {
    const LeaderObserver::Stats s = run.observer->stats();
    return s.stale_frames == 2 && s.foreign_messages == 2 && s.invalid_commands == 1;
  })) << "stale " << run.observer->stats().stale_frames << ", foreign " << run.observer->stats().foreign_messages
      << ", invalid commands " << run.observer->stats().invalid_commands;
  EXPECT_EQ(run.estimates->Count(), published) << "dropped input must not publish";
  // A frame delayed beyond the stale-input age: the clock is 0.5 s ahead of it.
  const int64_t delayed_utime = drive.utime();
  PublishClock(run.bus, delayed_utime + 500000, drive.tick + 10);
  run.bus.Publish("R2.DETECTIONS", drive.NextFrame(true));
  ASSERT_TRUE(testing::WaitFor([&] { return run.observer->stats().stale_frames == 3; }));
  // The agent goes on with fresh frames, unharmed by what it dropped.
  drive.tick += 10;
  PublishClock(run.bus, drive.utime(), drive.tick);
  const int64_t tick = drive.tick;
  run.bus.Publish("R2.DETECTIONS", drive.NextFrame(true));
  ASSERT_TRUE(run.estimates->WaitUntil([tick](const std::vector<leader_estimate_t>& all) {
    return all.back().tick == tick;
  }));
  ExpectWellFormed(run.estimates->Messages().back());
  EXPECT_EQ(run.observer->handler_errors(), 0u);
}

TEST(LeaderObserver, SurvivesMalformedMessagesAndGarbageValues) {
  ObserverRun run(LeaderObserverParams{});
  CircleDrive drive;
  Converge(run, drive, 40);
  // Wire-level garbage: truncated, a huge and a negative array length, a
  // command cut short. The Bus's guarded decode drops all of them.
  std::vector<uint8_t> bytes = testing::Encode(drive.NextFrame(true));
  run.bus.PublishRaw("R2.DETECTIONS", bytes.data(), bytes.size() / 2);
  constexpr size_t kNumDetectionsOffset = 8 + 8 + 4 + 8 + 1;  // hash, utime, robot, tick, frame_rejected
  bytes[kNumDetectionsOffset] = 0x7f;
  bytes[kNumDetectionsOffset + 1] = 0xff;
  run.bus.PublishRaw("R2.DETECTIONS", bytes.data(), bytes.size());
  bytes[kNumDetectionsOffset] = 0xff;
  run.bus.PublishRaw("R2.DETECTIONS", bytes.data(), bytes.size());
  command_t command{};
  command.robot = 2;
  const std::vector<uint8_t> command_bytes = testing::Encode(command);
  run.bus.PublishRaw("R2.CMD", command_bytes.data(), command_bytes.size() - 3);
  ASSERT_TRUE(testing::WaitFor([&] {
    return run.bus.decode_counters().Get("R2.DETECTIONS").rejected() == 3 &&
           run.bus.decode_counters().Get("R2.CMD").rejected() == 1;
  }));
  // Well-formed messages with garbage values: the core rejects the
  // measurement (predict only); nothing non-finite comes out.
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  const std::vector<detection_t> garbage[] = {
      {Detection(1, nan, 0.1, 0.02, 0.01)}, {Detection(1, 0.6, inf, 0.02, 0.01)},
      {Detection(1, -0.6, 0.1, 0.02, 0.01)}, {Detection(1, 0.6, 0.1, 0.0, -1.0)}};
  for (const auto& detections : garbage) {
    PublishClock(run.bus, drive.utime(), drive.tick);
    ASSERT_TRUE(run.FrameAndWait(Frame(2, drive.tick, drive.utime(), detections), run.estimates->Count() + 1));
    const leader_estimate_t e = run.estimates->Messages().back();
    ExpectWellFormed(e);
    EXPECT_EQ(e.status, kPredicting);
    drive.Answer(run);
  }
  // A frame judged corrupt by vision predicts only, even with a detection in it.
  PublishClock(run.bus, drive.utime(), drive.tick);
  detections_t rejected = drive.NextFrame(true);
  rejected.frame_rejected = true;
  ASSERT_TRUE(run.FrameAndWait(rejected, run.estimates->Count() + 1));
  EXPECT_EQ(run.estimates->Messages().back().status, kPredicting);
  drive.Answer(run);
  // And the agent goes on.
  PublishClock(run.bus, drive.utime(), drive.tick);
  ASSERT_TRUE(run.FrameAndWait(drive.NextFrame(true), run.estimates->Count() + 1));
  EXPECT_EQ(run.estimates->Messages().back().status, kTracking);
  EXPECT_EQ(run.observer->handler_errors(), 0u);
  EXPECT_EQ(run.observer->stats().frames_rejected, 1u);
}

TEST(LeaderObserver, SplitsThePredictionAtACommandThatArrivesMidInterval) {
  // Real time: the CMD answering frame k lands 20 ms after t_k. The interval
  // [t_k, t_k+1] is predicted with the old command for 20 ms, the new one for 30 ms.
  ObserverRun run(LeaderObserverParams{});
  LeaderEkf reference;
  const RangeBearing m{0.6, kPi, 0.024, kBearingSigma};
  PublishClock(run.bus, 0, 0);
  ASSERT_TRUE(run.FrameAndWait(Frame(2, 0, 0, {Detection(1, m.range, m.bearing, m.range_sigma, m.bearing_sigma)}), 1));
  reference.Step(0.0, {}, &m);
  run.Command(2, 0, 0, 0.3, 0.2);
  run.Command(2, 0, 20000, 0.5, -0.4);  // before frame 1 is sent; takes effect at 20 ms
  PublishClock(run.bus, kPeriodUs, 1);
  ASSERT_TRUE(run.FrameAndWait(Frame(2, 1, kPeriodUs, {}), 2));
  reference.Step(0.02, {0.3, 0.2}, nullptr);
  reference.Step(0.03, {0.5, -0.4}, nullptr);
  const leader_estimate_t e = run.estimates->Messages().back();
  for (int c = 0; c < 5; ++c) EXPECT_NEAR(e.state[static_cast<size_t>(c)], reference.mean()(c), 1e-12) << c;
  // Without the split (one 50 ms step with either command) ρ or β would differ
  // by O(0.2 · 0.02) — far above the tolerance.
  LeaderEkf unsplit;
  unsplit.Step(0.0, {}, &m);
  unsplit.Step(0.05, {0.5, -0.4}, nullptr);
  EXPECT_GT(std::abs(unsplit.mean()(LeaderEkf::kRho) - e.rho) + std::abs(unsplit.mean()(LeaderEkf::kBeta) - e.beta),
            1e-3);
}

TEST(LeaderObserver, ACommandRunsOutAfterTheStaleInputAge) {
  // The controller stops answering: its last command is in force for
  // stale_input_age, then the follower is taken to stand still.
  LeaderObserverParams params;
  params.stall_period = 100.0;  // no stall predictions: one interval, two pieces
  ObserverRun run(params);
  const RangeBearing m{0.6, kPi, 0.024, kBearingSigma};
  PublishClock(run.bus, 0, 0);
  ASSERT_TRUE(run.FrameAndWait(Frame(2, 0, 0, {Detection(1, m.range, m.bearing, m.range_sigma, m.bearing_sigma)}), 1));
  run.Command(2, 0, 0, 0.5, 0.3);
  PublishClock(run.bus, 500000, 10);
  ASSERT_TRUE(run.FrameAndWait(Frame(2, 10, 500000, {}), 2));
  LeaderEkf reference;
  reference.Step(0.0, {}, &m);
  reference.Step(params.stale_input_age, {0.5, 0.3}, nullptr);
  reference.Step(0.5 - params.stale_input_age, {}, nullptr);
  const leader_estimate_t e = run.estimates->Messages().back();
  for (int c = 0; c < 5; ++c) EXPECT_NEAR(e.state[static_cast<size_t>(c)], reference.mean()(c), 1e-12) << c;
  EXPECT_EQ(e.status, kPredicting);
}

// The leader's own detections (§V-B pair-wise): frame k is fused only once
// the leader's frame k is in, and the relative heading then comes from the
// two bearings of each other — right from the first frame, with the leader
// standing still, where the motion alone tells nothing of it.
TEST(LeaderObserver, FusesTheLeadersBearingOfTheFollowerAsTheRelativeHeading) {
  LeaderObserverParams params;
  params.use_leader_detections = true;
  ObserverRun run(params);
  const Pose leader{1.0, 0.4, 2.2};  // standing, facing away at 2.2 rad: φ = 2.2 − 0.3
  const Pose follower{0.0, 0.0, 0.3};
  std::mt19937 rng(3);
  leader_estimate_t last{};
  for (int64_t tick = 0; tick < 10; ++tick) {
    PublishClock(run.bus, tick * kPeriodUs, tick);
    const detections_t own = Frame(2, tick, tick * kPeriodUs, {NoisyDetection(1, follower, leader, rng)});
    run.bus.Publish(messages::RobotChannel(2, messages::kDetections), own);
    // Taken, but not fused before the leader's frame of the same tick (the
    // positive control: it is, once that frame comes).
    for (int wait = 0; wait < 3000 && run.observer->stats().frames < static_cast<uint64_t>(tick) + 1; ++wait) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_EQ(run.estimates->Count(), static_cast<size_t>(tick)) << "tick " << tick;
    const detections_t leaders = Frame(1, tick, tick * kPeriodUs, {NoisyDetection(2, leader, follower, rng)});
    run.bus.Publish(messages::RobotChannel(1, messages::kDetections), leaders);
    ASSERT_TRUE(run.estimates->WaitForCount(static_cast<size_t>(tick) + 1));
    last = run.estimates->Messages().back();
    run.Command(2, tick, tick * kPeriodUs, 0.0, 0.0);
  }
  // σ of the measured φ: √2 · 0.75°; ten frames of it.
  EXPECT_NEAR(WrapAngle(last.relative_heading - (2.2 - 0.3)), 0.0, 3 * kBearingSigma);
  EXPECT_LT(std::sqrt(last.covariance[2][2]), 2 * kBearingSigma);
  EXPECT_EQ(run.observer->stats().headings, 10u);
  EXPECT_EQ(run.observer->stats().leader_frames_missing, 0u);
}

TEST(LeaderObserver, DoesNotWaitForALeaderWhoseFrameIsSupersededOrWhoseProcessIsLost) {
  // Superseded: the follower's frame k + 1 arrives before the leader's frame
  // k; k is fused without it (predict + range-bearing, no heading).
  {
    LeaderObserverParams params;
    params.use_leader_detections = true;
    ObserverRun run(params);
    CircleDrive drive;
    PublishClock(run.bus, 0, 0);
    run.bus.Publish(messages::RobotChannel(2, messages::kDetections), drive.NextFrame(true));
    drive.Answer(run);
    PublishClock(run.bus, drive.utime(), drive.tick);
    run.bus.Publish(messages::RobotChannel(2, messages::kDetections), drive.NextFrame(true));
    ASSERT_TRUE(run.estimates->WaitForCount(1));
    EXPECT_EQ(run.estimates->Messages().front().tick, 0);
    EXPECT_EQ(run.observer->stats().leader_frames_missing, 1u);
  }
  // Lost: no heartbeat of the leader for teammate_lost_after on the wall
  // clock (never heard since the start counts): frames go on without it.
  {
    agents::WallClock wall;
    LeaderObserverParams params;
    params.use_leader_detections = true;
    params.wall_clock = &wall;
    params.teammate_lost_after = 0.2;
    ObserverRun run(params);
    CircleDrive drive;
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    for (int k = 0; k < 5; ++k) {
      PublishClock(run.bus, drive.utime(), drive.tick);
      ASSERT_TRUE(run.FrameAndWait(drive.NextFrame(true), static_cast<size_t>(k) + 1)) << "frame " << k;
      drive.Answer(run);
    }
    EXPECT_EQ(run.observer->stats().leader_frames_missing, 5u);
    EXPECT_EQ(run.observer->stats().headings, 0u);
  }
}

TEST(LeaderObserverParams, BadParametersThrowNamingTheField) {
  LeaderObserverParams params;
  params.leaders = {2};  // the follower itself
  try {
    params.Validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("LeaderObserverParams.leaders"), std::string::npos) << e.what();
  }
  params = {};
  params.leaders = {1, 1};
  EXPECT_THROW(params.Validate(), std::invalid_argument);
  params = {};
  params.stale_input_age = 0;
  EXPECT_THROW(params.Validate(), std::invalid_argument);
  params = {};
  params.ekf.lost_after = -1;
  EXPECT_THROW(params.Validate(), std::invalid_argument);
}


// A follower held back by a load it pushes (the box of §VI-B.4): it commands
// 0.3 m/s and makes 0.2 m/s, as its leader 0.8 m ahead does, so the leader
// stays where it is in the follower's camera. From the range-bearing alone
// the follower's model reads that as a leader at 0.3 m/s (the feed-forward
// of eqs. 2–3 then winds up); with the leader's own commands measured
// (use_leader_commands) v_i stays at what the leader does.
// The observer's v_i after 10 s of a leader seen still, 0.8 m ahead, while
// the leader commands `leader_v` and the follower `follower_v`; NAN if the
// agent stalled or (with use_leader_commands) missed the leader's commands.
double LeaderSpeedOfAStillLeader(const LeaderObserverParams& params, double leader_v, double follower_v) {
  ObserverRun run(params);
  constexpr int kFrames = 200;  // 10 s
  for (int64_t tick = 0; tick < kFrames; ++tick) {
    const int64_t utime = tick * kPeriodUs;
    PublishClock(run.bus, utime, tick);
    const bool ok = run.FrameAndWait(Frame(2, tick, utime, {Detection(1, 0.8, 0.0, 0.02, kBearingSigma)}),
                                     static_cast<size_t>(tick) + 1);
    if (!ok) return NAN;
    run.Command(1, tick, utime, leader_v, 0.0);    // the leader's, for [t_k, t_k+1]
    run.Command(2, tick, utime, follower_v, 0.0);  // the follower's own
  }
  if (params.use_leader_commands && run.observer->stats().leader_velocities < kFrames - 5) return NAN;
  return run.estimates->Messages().back().leader_v;
}

double LeaderSpeedOfHeldBackFollower(bool use_leader_commands) {
  LeaderObserverParams params;
  params.use_leader_detections = false;
  params.use_leader_commands = use_leader_commands;
  return LeaderSpeedOfAStillLeader(params, 0.2, 0.3);
}

TEST(LeaderObserver, LeaderCommandsKeepAHeldBackFollowerFromWindingUp) {
  EXPECT_NEAR(LeaderSpeedOfHeldBackFollower(false), 0.3, 0.03) << "the wind-up this mechanism is for";
  EXPECT_NEAR(LeaderSpeedOfHeldBackFollower(true), 0.2, 0.02);
}

// A leader that is itself a follower deep in a chain (the scale scenarios'
// S S C robots on their curvature limit) swings its turn rate from one
// control period to the next: here ±0.5 rad/s, switched every 0.4 s, at
// 0.3 m/s. Its command for [t_k, t_k+1] is known at frame k + 1
// (use_leader_commands, lockstep); the relative heading φ of the state
// integrates ω_i − ω_j over that interval (eq. 29), so the command must be
// fused before the interval is predicted: one period late, every switch
// puts Δω ΔT = 0.05 rad into φ, which the range-bearing frames correct only
// slowly. Returns the mean |φ̂ − φ| over the last 10 s of 15 (the follower
// under FollowerLaw, the detector's noise).
double RelativeHeadingErrorBehindASwingingLeader() {
  LeaderObserverParams params;
  params.use_leader_detections = false;
  params.use_leader_commands = true;
  ObserverRun run(params);
  std::mt19937 rng(7);
  Pose leader{1.0, 0.0, 0.0};
  Pose follower{0.45, 0.05, 0.0};
  constexpr int kFrames = 300;
  double error_sum = 0;
  int error_count = 0;
  for (int64_t tick = 0; tick < kFrames; ++tick) {
    const int64_t utime = tick * kPeriodUs;
    PublishClock(run.bus, utime, tick);
    if (!run.FrameAndWait(Frame(2, tick, utime, {NoisyDetection(1, follower, leader, rng)}),
                          static_cast<size_t>(tick) + 1)) {
      return NAN;
    }
    const leader_estimate_t e = run.estimates->Messages().back();
    if (tick >= 100) {
      error_sum += std::abs(WrapAngle(e.relative_heading - (leader.theta - follower.theta)));
      ++error_count;
    }
    const double leader_omega = (tick / 8) % 2 == 0 ? 0.5 : -0.5;
    const auto [v, omega] = FollowerLaw(leader, 0.3, leader_omega, follower);
    run.Command(1, tick, utime, 0.3, leader_omega);  // the leader's, for [t_k, t_k+1]
    run.Command(2, tick, utime, v, omega);           // the follower's own
    leader = ExactStep(leader, 0.3, leader_omega, 0.05);
    follower = ExactStep(follower, v, omega, 0.05);
  }
  if (run.observer->stats().leader_velocities < kFrames - 5) return NAN;
  return error_sum / error_count;
}

TEST(LeaderObserver, ALeadersCommandMovesItOverTheIntervalItIsFor) {
  // Bound: a quarter of the 0.05 rad one late command puts into φ; the
  // bearing noise alone (0.75°, two lines of sight) leaves about 0.005 rad.
  // Measured: 0.003 rad fused first, 0.019 fused after the interval.
  EXPECT_LT(RelativeHeadingErrorBehindASwingingLeader(), 0.0125);
}

// A chain of followers in line on car-like trucks with the default lag (τ =
// 0.15 s, a_max 1 m/s²), each one metre behind its leader and keeping it
// with the law a straight line leaves of eqs. 2-3: v_j = v_i + k1 (ρ − 1 m),
// v_i and ρ from its own observer (use_leader_commands, k1 = 0.3: the scale
// configs'), its range-bearing frames under the geometric sensor's measured
// noise (σ_ρ = 0.0041 ρ², σ_β = 0.035° + 0.011° ρ). R1 steps from 0.1 to
// 0.3 m/s at 10 s. Returns each follower's largest |ρ − 1 m| [m] over 10-30 s
// (truth), by link; empty if an observer stalled. Each link hands its
// leader's motion on as (k1 + s L) / (s + k1): L = e^(−s ΔT) / (1 + τ s)
// when the follower commands the leader's modelled velocity, which its own
// truck then lags (a gain up to 1.045 a link), L = e^(−s ΔT) with the lag
// undone (compensate_truck_lag; 1.015).
std::vector<double> PeakSeparationErrorsOfAChain(bool compensate_truck_lag) {
  constexpr int kFollowers = 15;
  constexpr double kSpacing = 1.0, kGain = 0.3, kDt = 0.05;
  agents::Bus bus("memq://");
  agents::SimulatedClock clock;
  bus.DriveClock(&clock);
  const controllers::TruckLimits truck;
  std::vector<std::unique_ptr<Collector<leader_estimate_t>>> estimates;
  std::vector<std::unique_ptr<LeaderObserver>> observers;
  for (int j = 2; j <= kFollowers + 1; ++j) {
    LeaderObserverParams params;
    params.follower = j;
    params.leaders = {j - 1};
    params.use_leader_detections = false;
    params.use_leader_commands = true;
    params.compensate_truck_lag = compensate_truck_lag;
    params.follower_truck = truck;
    params.leader_trucks = {truck};
    estimates.push_back(
        std::make_unique<Collector<leader_estimate_t>>(bus, messages::RobotChannel(j, messages::kLeaderEstimate)));
    observers.push_back(std::make_unique<LeaderObserver>(bus, clock, params));
  }
  bus.Start();
  for (auto& observer : observers) observer->Start();
  std::vector<controllers::CarLikeTruck> trucks;
  for (int r = 0; r <= kFollowers; ++r) trucks.emplace_back(truck, controllers::Pose{-r * kSpacing, 0.0, 0.0});
  std::mt19937 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> peaks(kFollowers, 0.0);
  bool stalled = false;
  for (int64_t tick = 0; tick < 600 && !stalled; ++tick) {
    const int64_t utime = tick * kPeriodUs;
    PublishClock(bus, utime, tick);
    for (int j = 2; j <= kFollowers + 1; ++j) {
      const double range = trucks[j - 2].pose().x - trucks[j - 1].pose().x;
      const double range_sigma = 0.0041 * range * range;
      const double bearing_sigma = (0.035 + 0.011 * range) * kPi / 180;
      bus.Publish(messages::RobotChannel(j, messages::kDetections),
                  Frame(j, tick, utime,
                        {Detection(j - 1, range + range_sigma * normal(rng), bearing_sigma * normal(rng), range_sigma,
                                   bearing_sigma)}));
    }
    std::vector<double> commands{tick * kDt < 10.0 ? 0.1 : 0.3};
    for (int j = 2; j <= kFollowers + 1; ++j) {
      if (!estimates[j - 2]->WaitForCount(static_cast<size_t>(tick) + 1)) {
        stalled = true;
        break;
      }
      const leader_estimate_t e = estimates[j - 2]->Messages().back();
      commands.push_back(e.leader_v + kGain * (e.rho - kSpacing));
    }
    if (stalled) break;
    for (int r = 1; r <= kFollowers + 1; ++r) {
      command_t c{};
      c.utime = utime;
      c.robot = r;
      c.tick = tick;
      c.seq = tick;
      c.v = commands[r - 1];
      bus.Publish(messages::RobotChannel(r, messages::kCommand), c);
    }
    for (int r = 0; r <= kFollowers; ++r) trucks[r].Step({commands[r], 0.0}, kDt);
    if (tick * kDt < 10.0) continue;
    for (int j = 1; j <= kFollowers; ++j) {
      peaks[j - 1] = std::max(peaks[j - 1], std::abs(trucks[j - 1].pose().x - trucks[j].pose().x - kSpacing));
    }
  }
  for (auto& observer : observers) observer->Stop();
  bus.Stop();
  if (stalled) return {};
  return peaks;
}

TEST(LeaderObserver, AChainFedItsLeadersVelocityWithTheTruckLagUndoneDoesNotAmplifyAStep) {
  // Bounds: the step costs the first link 0.2 m/s × ΔT ≈ 1 cm with the lag
  // undone, 0.2 m/s × (τ + ΔT) ≈ 4 cm without (a linear model of the chain
  // above: 1.0 and 3.8 cm, the 15th link 1.2 and 5.3 cm). Measured: 0.96 and
  // 4.7 cm, the 15th 1.13 and 8.5 cm (the filter's v_i lags a step too).
  const std::vector<double> led = PeakSeparationErrorsOfAChain(true);
  ASSERT_EQ(15u, led.size()) << "an observer stalled";
  for (size_t k = 0; k < led.size(); ++k) EXPECT_LT(led[k], 0.02) << "link " << k + 1;
  EXPECT_LT(led.back(), 1.5 * led.front());
  const std::vector<double> lagging = PeakSeparationErrorsOfAChain(false);
  ASSERT_EQ(15u, lagging.size()) << "an observer stalled";
  EXPECT_GT(lagging.front(), 0.03) << "the lag this mechanism undoes";
  EXPECT_GT(lagging.back(), 1.3 * lagging.front()) << "and its growth down the chain";
}

// A teammate behind the follower read as its leader (a band's colour
// misread far away: the 30-robot wedge's green-orange collar at 3.8 m taken
// for the green-yellow leader at 2 m) in every frame for 1 s, scoring a
// better shape than the real collar, which is seen too. The observer takes
// the candidate its track explains: the estimate stays on the leader.
// Taking the best quality instead, the filter gates the phantom, re-
// initializes on it after max_consecutive_rejections frames and jumps 1.8 m.
TEST(LeaderObserver, OfTwoCandidatesOfItsLeaderItTakesTheOneItsTrackExplains) {
  LeaderObserverParams params;
  params.use_leader_detections = false;
  ObserverRun run(params);
  std::mt19937 rng(11);
  const Pose follower{0.0, 0.0, 0.0};
  const Pose leader{1.7, 1.0, 0.0};   // 1.97 m at 30°
  const Pose phantom{-3.8, 0.0, 0.0};  // 3.8 m behind
  double worst_range_error = 0;
  for (int64_t tick = 0; tick < 60; ++tick) {
    const int64_t utime = tick * kPeriodUs;
    PublishClock(run.bus, utime, tick);
    std::vector<detection_t> seen{NoisyDetection(1, follower, leader, rng)};
    seen.back().quality = 0.56f;
    if (tick >= 20 && tick < 40) {
      seen.push_back(NoisyDetection(1, follower, phantom, rng));
      seen.back().quality = 0.60f;
    }
    ASSERT_TRUE(run.FrameAndWait(Frame(2, tick, utime, seen), static_cast<size_t>(tick) + 1));
    const leader_estimate_t e = run.estimates->Messages().back();
    if (tick >= 5) worst_range_error = std::max(worst_range_error, std::abs(e.rho - std::hypot(1.7, 1.0)));
    run.Command(2, tick, utime, 0.0, 0.0);
  }
  // σ_ρ is 4 % of the range (8 cm); the phantom is 1.8 m off.
  EXPECT_LT(worst_range_error, 0.15);
  EXPECT_EQ(run.estimates->Messages().back().status, kTracking);
}

// A leader that holds back on a carried object by its grasp pressure
// (controllers/grasp_pressure.h): it commands 0.175 m/s and, pushed by the
// object's squeeze, makes 0.2 m/s, as its follower does 0.8 m behind it. Its
// pace, not its command, is what the laws feed forward: with its offset
// known the observer measures 0.2 m/s from its commands; without, the
// command's 0.175 m/s, and the offsets would cancel through the feed-forward.
double LeaderSpeedOfAHeldLeader(bool offset_known) {
  LeaderObserverParams params;
  params.use_leader_detections = false;
  params.use_leader_commands = true;
  if (offset_known) params.leader_grasp_offsets = {-0.025};
  return LeaderSpeedOfAStillLeader(params, 0.175, 0.2);
}

TEST(LeaderObserver, ALeaderHoldingBackOnACarriedObjectIsMeasuredAtItsPace) {
  EXPECT_NEAR(LeaderSpeedOfAHeldLeader(false), 0.175, 0.005) << "its command, without its offset";
  EXPECT_NEAR(LeaderSpeedOfAHeldLeader(true), 0.2, 0.005);
}

TEST(LeaderObserver, RejectsBadLeaderCommandParams) {
  LeaderObserverParams params;
  params.leader_command_speed_sigma = 0.0;
  EXPECT_THROW(params.Validate(), std::invalid_argument);
  params = {};
  params.leader_trucks.resize(2);  // one leader
  EXPECT_THROW(params.Validate(), std::invalid_argument);
  params = {};
  params.leader_grasp_offsets = {-0.025, 0.0125};  // one leader
  EXPECT_THROW(params.Validate(), std::invalid_argument);
  params = {};
  params.leader_grasp_offsets = {NAN};
  EXPECT_THROW(params.Validate(), std::invalid_argument);
}

}  // namespace
}  // namespace omniform::estimators
