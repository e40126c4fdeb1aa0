// TruckLink against a fake truck on a pseudo-terminal, over memq://.
#include "omniform/bridge/truck_link.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "agents/test_util.h"
#include "bridge/fake_truck.h"

namespace omniform::bridge {
namespace {

using omniform::testing::WaitFor;
using testing::FakeTruck;
using testing::ReceivedFrame;

// Collects the link's report lines.
class Reports {
 public:
  Reporter sink() {
    return [this](const std::string& line) {
      std::lock_guard lock(mutex_);
      lines_.push_back(line);
    };
  }
  int Count(const std::string& part) const {
    std::lock_guard lock(mutex_);
    int n = 0;
    for (const std::string& line : lines_) n += line.find(part) != std::string::npos ? 1 : 0;
    return n;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::string> lines_;
};

struct Rig {
  // `before_start` subscribes what the test listens to before the bus runs.
  // `simulated_clock`: the link runs on sim_clock (the test moves it), not the wall clock.
  explicit Rig(double reconnect_period = 1.0, double resend_period = 0.1,
               const std::function<void(agents::Bus&)>& before_start = {}, bool simulated_clock = false) {
    TruckLinkParams params;
    params.robot = 2;
    params.serial.device = truck.path();
    params.serial.baud = 115200;
    params.serial.reconnect_period = reconnect_period;
    params.serial.resend_period = resend_period;
    params.watchdog_timeout = 0.25;
    agents::Clock& link_clock = simulated_clock ? static_cast<agents::Clock&>(sim_clock) : clock;
    link = std::make_unique<TruckLink>(bus, link_clock, params, calibration, reports.sink());
    if (before_start) before_start(bus);
    bus.Start();
    link->Start();
  }
  ~Rig() {
    link->Stop();
    bus.Stop();
  }
  // A command on R2.CMD; `robot` is the message's own robot field.
  void Command(double v, double omega, int robot = 2) {
    omniform_msgs::command_t c{};
    c.robot = robot;
    c.seq = seq++;
    c.v = v;
    c.omega = omega;
    bus.Publish(messages::RobotChannel(2, messages::kCommand), c);
  }

  FakeTruck truck;
  agents::Bus bus{"memq://"};
  agents::WallClock clock;
  agents::SimulatedClock sim_clock;
  DriveCalibration calibration{config::DriveCalibrationConfig{}, config::TruckParams{}};
  Reports reports;
  std::unique_ptr<TruckLink> link;
  int64_t seq = 0;
};

bool HasFrame(const FakeTruck& truck, int throttle, int steering) {
  for (const ReceivedFrame& f : truck.frames()) {
    if (f.command.throttle == throttle && f.command.steering == steering && (f.command.flags & kFlagStop) == 0) {
      return true;
    }
  }
  return false;
}

TEST(TruckLink, HoldsTheTruckStoppedUntilTheFirstCommand) {
  Rig rig;
  ASSERT_TRUE(WaitFor([&] { return rig.truck.frame_count() >= 2; }));
  for (const ReceivedFrame& f : rig.truck.frames()) {
    EXPECT_EQ(f.command.throttle, 0);
    EXPECT_EQ(f.command.flags & kFlagStop, kFlagStop);
    EXPECT_EQ(f.command.flags & kFlagWatchdog, 0);  // waiting, not a watchdog stop
  }
  EXPECT_EQ(rig.reports.Count("no fresh command"), 0);
}

TEST(TruckLink, CommandsReachTheTruckPerTheCalibration) {
  Rig rig;
  const double wheelbase = config::TruckParams{}.wheelbase;
  // v = 0.5 m/s, φ = 0.2 rad: throttle 10 + 50 = 60, steering 0.2 / 30° · 127 = 48.5 → 49.
  rig.Command(0.5, 0.5 * std::tan(0.2) / wheelbase);
  ASSERT_TRUE(WaitFor([&] { return HasFrame(rig.truck, 60, 49); }));
  // Reversing and turning right: v = −0.3, φ = −0.1 → −40, −24.3 → −24.
  rig.Command(-0.3, -0.3 * std::tan(-0.1) / wheelbase);
  ASSERT_TRUE(WaitFor([&] { return HasFrame(rig.truck, -40, -24); }));
  // Saturated: the flag tells the truck.
  rig.Command(3.0, 0.0);
  ASSERT_TRUE(WaitFor([&] { return HasFrame(rig.truck, 127, 0); }));
  bool flagged = false;
  for (const ReceivedFrame& f : rig.truck.frames()) flagged |= f.command.throttle == 127 && (f.command.flags & kFlagSaturated);
  EXPECT_TRUE(flagged);
  // A command for another robot, on our channel by mistake, is not ours.
  rig.Command(0.8, 0.0, 3);
  ASSERT_TRUE(WaitFor([&] { return rig.link->stats().ignored_commands == 1; }));
  EXPECT_FALSE(HasFrame(rig.truck, 90, 0));
  // Sequence numbers increase by one per frame sent.
  const std::vector<ReceivedFrame> frames = rig.truck.frames();
  for (size_t i = 1; i < frames.size(); ++i) {
    EXPECT_EQ(static_cast<uint8_t>(frames[i].command.seq - frames[i - 1].command.seq), 1) << i;
  }
}

// On a simulated clock (the link's timers and its watchdog read the clock
// it is given), so that the 0.25 s are the link's own and not the wall time
// of a loaded machine: the link polls exactly when the test moves the clock.
TEST(TruckLink, StopsWithinTheWatchdogTimeoutOfTheLastCommand) {
  // Resending every 0.1 s: the resend at 0.245 s is the positive control —
  // the poll that must not stop the truck yet ran, and its frame arrived.
  Rig rig(/*reconnect_period=*/1.0, /*resend_period=*/0.1, {}, /*simulated_clock=*/true);
  constexpr int64_t kMs = 1000;
  int64_t now = 1000 * kMs;
  rig.sim_clock.Advance(now);  // the first poll opens the port
  ASSERT_TRUE(WaitFor([&] { return rig.link->stats().connected && rig.truck.frame_count() >= 1; }, 30.0));
  const auto count = [&](int throttle, bool watchdog) {
    size_t n = 0;
    for (const ReceivedFrame& f : rig.truck.frames()) {
      n += f.command.throttle == throttle && ((f.command.flags & kFlagWatchdog) != 0) == watchdog;
    }
    return n;
  };
  // 20 Hz commands for 0.5 s, each with its own speed so that the frame each
  // one produced can be told from the repeats: throttle 10 + 100 · v.
  for (int i = 0; i < 10; ++i) {
    rig.Command(0.2 + 0.01 * i, 0.0);
    const int throttle = 10 + 20 + i;
    ASSERT_TRUE(WaitFor([&] { return count(throttle, false) >= 1; }, 30.0)) << "command " << i;
    if (i < 9) rig.sim_clock.Advance(now += 50 * kMs);
  }
  const int last_throttle = 10 + 29;  // v = 0.29, taken at `now`
  const size_t sent = count(last_throttle, false);
  // 5 ms short of the timeout: the last command resent, no stop.
  rig.sim_clock.Advance(now + 245 * kMs);
  ASSERT_TRUE(WaitFor([&] { return count(last_throttle, false) > sent || count(0, true) > 0; }, 30.0));
  EXPECT_GT(count(last_throttle, false), sent) << "the resend (positive control)";
  EXPECT_EQ(rig.link->stats().watchdog_stops, 0u);
  EXPECT_EQ(count(0, true), 0u) << "stopped before the timeout";
  // At the timeout: the stop.
  rig.sim_clock.Advance(now + 250 * kMs);
  ASSERT_TRUE(WaitFor([&] { return count(0, true) >= 1; }, 30.0));
  EXPECT_EQ(rig.link->stats().watchdog_stops, 1u);
  const std::vector<ReceivedFrame> frames = rig.truck.frames();
  const auto stop = std::find_if(frames.begin(), frames.end(),
                                 [](const ReceivedFrame& f) { return (f.command.flags & kFlagWatchdog) != 0; });
  ASSERT_NE(stop, frames.end());
  EXPECT_EQ(stop->command.throttle, 0);
  EXPECT_EQ(stop->command.steering, 0);
  EXPECT_EQ(stop->command.flags & kFlagStop, kFlagStop);
  // Nothing but the last command between it and the stop.
  const auto last_command = std::find_if(frames.begin(), frames.end(),
                                         [&](const ReceivedFrame& f) { return f.command.throttle == last_throttle; });
  for (auto f = last_command; f < stop; ++f) EXPECT_EQ(f->command.throttle, last_throttle);
  EXPECT_EQ(rig.reports.Count("no fresh command on R2.CMD"), 1);
  // Still stopped 0.3 s later: the stop resent (the positive control again), no second stop.
  const size_t frames_before = rig.truck.frame_count();
  rig.sim_clock.Advance(now + 550 * kMs);
  ASSERT_TRUE(WaitFor([&] { return rig.truck.frame_count() > frames_before; }, 30.0));
  EXPECT_EQ(rig.truck.frames().back().command.throttle, 0);
  EXPECT_EQ(rig.link->stats().watchdog_stops, 1u);
  // The next command drives again.
  rig.Command(0.5, 0.0);
  ASSERT_TRUE(WaitFor([&] { return HasFrame(rig.truck, 60, 0); }, 30.0));
  EXPECT_EQ(rig.reports.Count("fresh commands again"), 1);
}

TEST(TruckLink, MalformedBytesFromTheTruckAreCountedAndSkipped) {
  Rig rig;
  ASSERT_TRUE(WaitFor([&] { return rig.link->stats().connected; }));
  ASSERT_TRUE(WaitFor([&] { return rig.truck.frame_count() >= 1; }));  // the bridge has the port in raw mode
  std::vector<uint8_t> noise = {0x00, 0x11, 0x22, 0x33, 0x44};
  FrameBytes bad = EncodeStatusFrame({7, kTruckRadioUp, 72});
  bad[6] = static_cast<uint8_t>(bad[6] ^ 0x0F);
  ASSERT_NE(bad[6], kStartByte);
  noise.insert(noise.end(), bad.begin(), bad.end());
  rig.truck.Send(noise);
  const FrameBytes good = EncodeStatusFrame({8, kTruckRadioUp, 71});
  rig.truck.Send({good.begin(), good.begin() + 3});  // a frame in two pieces
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  rig.truck.Send({good.begin() + 3, good.end()});
  ASSERT_TRUE(WaitFor([&] { return rig.link->stats().status_frames == 1; }));
  const TruckLinkStats stats = rig.link->stats();
  EXPECT_EQ(stats.decoder.bad_checksum, 1u);
  EXPECT_EQ(stats.decoder.skipped_bytes, 5u + 6u);
  EXPECT_EQ(stats.last_status.seq, 8);
  EXPECT_EQ(stats.last_status.battery_decivolts, 71);
  EXPECT_TRUE(stats.connected);
  EXPECT_EQ(stats.disconnects, 0u);
  // The link goes on: a command still gets through.
  rig.Command(0.5, 0.0);
  ASSERT_TRUE(WaitFor([&] { return HasFrame(rig.truck, 60, 0); }));
}

TEST(TruckLink, AVanishedDeviceIsReportedAndReconnected) {
  Rig rig(/*reconnect_period=*/0.1);
  ASSERT_TRUE(WaitFor([&] { return rig.link->stats().connected; }));
  rig.truck.Disconnect();  // unplugged
  ASSERT_TRUE(WaitFor([&] { return rig.link->stats().disconnects == 1; }));
  EXPECT_FALSE(rig.link->stats().connected);
  EXPECT_EQ(rig.reports.Count("the device vanished"), 1);
  // Commands go on meanwhile; the truck gets the current one on reconnect.
  for (int i = 0; i < 5; ++i) {
    rig.Command(0.4, 0.0);
    std::this_thread::sleep_for(std::chrono::milliseconds(40));
  }
  rig.truck.Connect();  // plugged in again: a new pty behind the same path
  // Keep commanding while the link reopens (at most one 0.1 s period).
  ASSERT_TRUE(WaitFor([&] {
    rig.Command(0.4, 0.0);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return HasFrame(rig.truck, 50, 0);
  }));
  const TruckLinkStats stats = rig.link->stats();
  EXPECT_TRUE(stats.connected);
  EXPECT_EQ(stats.reconnects, 1u);
  EXPECT_EQ(stats.disconnects, 1u);
  EXPECT_EQ(rig.reports.Count("reconnected after"), 1);
}

TEST(TruckLink, AnAbsentDeviceIsRetriedAndOpenedWhenItAppears) {
  FakeTruck truck;
  truck.Disconnect();  // the symlink now points at a pty that is gone
  agents::Bus bus("memq://");
  agents::WallClock clock;
  Reports reports;
  TruckLinkParams params;
  params.serial.device = truck.path();
  params.serial.reconnect_period = 0.05;
  TruckLink link(bus, clock, params, DriveCalibration({}, {}), reports.sink());
  bus.Start();
  link.Start();
  ASSERT_TRUE(WaitFor([&] { return reports.Count("No such file or directory") == 1; }));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // several failed retries: said once
  EXPECT_EQ(reports.Count("No such file or directory"), 1);
  EXPECT_FALSE(link.stats().connected);
  truck.Connect();  // plugged in
  ASSERT_TRUE(WaitFor([&] { return link.stats().connected && truck.frame_count() >= 1; }));
  EXPECT_EQ(reports.Count("opened after"), 1);
  EXPECT_EQ(link.stats().reconnects, 0u);  // a first open, not a reconnect
  EXPECT_EQ(truck.frames()[0].command.flags & kFlagStop, kFlagStop);  // no command yet: held stopped
  link.Stop();
  bus.Stop();
}

TEST(TruckLink, StopSendsAShutdownStopFrame) {
  Rig rig;
  rig.Command(0.5, 0.0);
  ASSERT_TRUE(WaitFor([&] { return HasFrame(rig.truck, 60, 0); }));
  rig.link->Stop();
  ASSERT_TRUE(WaitFor([&] {
    const auto frames = rig.truck.frames();
    return !frames.empty() && (frames.back().command.flags & kFlagShutdown) != 0;
  }));
  const CommandFrame last = rig.truck.frames().back().command;
  EXPECT_EQ(last.throttle, 0);
  EXPECT_EQ(last.flags & kFlagStop, kFlagStop);
}

TEST(TruckLink, PublishesItsOwnHeartbeat) {
  std::atomic<int> beats{0};
  auto mailbox = std::make_shared<agents::Mailbox>();
  agents::Bus::SubscriptionId id = 0;
  Rig rig(1.0, 0.1, [&](agents::Bus& bus) {
    id = bus.Subscribe<omniform_msgs::heartbeat_t>(BridgeHeartbeatChannel(2), mailbox,
                                                   [&](const omniform_msgs::heartbeat_t& beat) {
                                                     if (beat.process == "formation_bridge" && beat.robot == 2) ++beats;
                                                   });
  });
  const bool beat = WaitFor([&] {
    agents::Mailbox::Item item;
    while (mailbox->Wait(&item, std::chrono::steady_clock::now()) == agents::Mailbox::WaitResult::kItem) item.run();
    return beats.load() >= 1;
  });
  rig.bus.Unsubscribe(id);
  mailbox->Close();  // queued deliveries hold the subscriber, which holds the mailbox
  EXPECT_TRUE(beat);
}

}  // namespace
}  // namespace omniform::bridge
