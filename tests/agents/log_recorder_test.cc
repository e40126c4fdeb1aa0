#include "omniform/agents/log_recorder.h"

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "agents/test_util.h"
#include "omniform/agents/clock.h"
#include "omniform/messages/guarded_decode.h"

namespace omniform::agents {
namespace {

std::string TempLog() {
  char path[] = "/tmp/omniform_recorder_XXXXXX";
  const int fd = mkstemp(path);
  if (fd >= 0) close(fd);
  return path;
}

// A burst larger than the disk keeps up with: after Drain() and Stop() the
// file holds every message, in order, byte for byte, and nothing is dropped
// (the queue bound is not reached). Stop() alone would discard what is queued.
TEST(LogRecorder, DrainWritesEverythingQueuedBeforeStop) {
  for (const bool direct : {true, false}) {
    const std::string path = TempLog();
    Bus bus("memq://", BusOptions{direct});
    WallClock clock;
    LogRecorder recorder(bus, clock, path);
    bus.Start();
    recorder.Start();
    constexpr int kMessages = 600;
    std::vector<uint8_t> payload(48 * 1024);
    for (int i = 0; i < kMessages; ++i) {
      payload[0] = static_cast<uint8_t>(i);
      payload[1] = static_cast<uint8_t>(i >> 8);
      ASSERT_TRUE(bus.PublishRaw("R1.IMAGE", payload.data(), payload.size()));
    }
    ASSERT_TRUE(recorder.Drain(30.0));
    recorder.Stop();
    bus.Stop();
    EXPECT_EQ(0u, recorder.dropped());
    EXPECT_EQ(static_cast<uint64_t>(kMessages), recorder.written());
    lcm::LogFile log(path, "r");
    ASSERT_TRUE(log.good());
    int read = 0;
    while (const lcm::LogEvent* event = log.readNextEvent()) {
      ASSERT_EQ("R1.IMAGE", event->channel);
      ASSERT_EQ(static_cast<int32_t>(payload.size()), event->datalen);
      const auto* bytes = static_cast<const uint8_t*>(event->data);
      EXPECT_EQ(read, bytes[0] | (bytes[1] << 8));
      ++read;
    }
    EXPECT_EQ(kMessages, read) << (direct ? "direct" : "through LCM");
    std::remove(path.c_str());
  }
}

// A lockstep run (the Bus drives the SimulatedClock from SIM.CLOCK, as in
// formation_sim): each event carries the simulated time at which it was
// delivered, so the log spans the simulated time, however fast the run went,
// and lcm-logplayer plays it at the run's own pace (log_recorder.h).
TEST(LogRecorder, ALockstepRunsLogCarriesSimulatedTime) {
  for (const bool direct : {true, false}) {
    const std::string path = TempLog();
    Bus bus("memq://", BusOptions{direct});
    SimulatedClock sim_clock;
    bus.DriveClock(&sim_clock);
    WallClock wall_clock;
    LogRecorder recorder(bus, wall_clock, path);
    bus.Start();
    recorder.Start();
    constexpr int kTicks = 200;
    constexpr int64_t kTickUs = 50000;  // ΔT = 50 ms
    for (int64_t k = 0; k < kTicks; ++k) {
      omniform_msgs::sim_clock_t clock{};
      clock.utime = k * kTickUs;
      clock.tick = k;
      clock.running = true;
      ASSERT_TRUE(bus.Publish(messages::kSimClockChannel, clock));
      // LCM's dispatch thread advances the clock: each tick's answers come
      // after it did, as in lockstep, where the simulator waits for them.
      if (!direct) {
        ASSERT_TRUE(testing::WaitFor([&] { return sim_clock.NowMicros() == k * kTickUs; }));
      }
      for (int robot = 1; robot <= 3; ++robot) {
        ASSERT_TRUE(bus.Publish("R" + std::to_string(robot) + ".CMD", testing::Command(k)));
      }
    }
    ASSERT_TRUE(recorder.Drain(30.0));
    recorder.Stop();
    bus.Stop();
    const char* how = direct ? "direct" : "through LCM";
    lcm::LogFile log(path, "r");
    ASSERT_TRUE(log.good());
    int commands = 0;
    int64_t previous = 0;
    int64_t first = -1;
    while (const lcm::LogEvent* event = log.readNextEvent()) {
      if (first < 0) first = event->timestamp;
      EXPECT_GE(event->timestamp, previous) << how;
      previous = event->timestamp;
      omniform_msgs::command_t command;
      if (event->channel == messages::kSimClockChannel) continue;
      ASSERT_EQ(messages::DecodeStatus::kOk,
                messages::GuardedDecode(event->data, static_cast<size_t>(event->datalen), &command));
      EXPECT_EQ(command.seq * kTickUs, event->timestamp) << how << ": tick " << command.seq << " on " << event->channel;
      ++commands;
    }
    EXPECT_EQ(3 * kTicks, commands) << how;
    EXPECT_EQ(0, first) << how;
    EXPECT_EQ((kTicks - 1) * kTickUs, previous) << how << ": the log spans the simulated time";
    std::remove(path.c_str());
  }
}

// Without a simulated clock the events carry wall time; publishers on
// several threads hand messages over in an order that their wall times need
// not follow, and the log's times still never go back.
TEST(LogRecorder, EventTimesNeverDecrease) {
  const std::string path = TempLog();
  Bus bus("memq://");
  WallClock clock;
  LogRecorder recorder(bus, clock, path);
  bus.Start();
  recorder.Start();
  const int64_t start_us = clock.NowMicros();
  std::vector<std::thread> publishers;
  for (int robot = 1; robot <= 4; ++robot) {
    publishers.emplace_back([&bus, robot] {
      for (int64_t i = 0; i < 1000; ++i) bus.Publish("R" + std::to_string(robot) + ".CMD", testing::Command(i));
    });
  }
  for (std::thread& publisher : publishers) publisher.join();
  ASSERT_TRUE(recorder.Drain(30.0));
  recorder.Stop();
  bus.Stop();
  lcm::LogFile log(path, "r");
  ASSERT_TRUE(log.good());
  int64_t previous = 0;
  int events = 0;
  int backwards = 0;
  while (const lcm::LogEvent* event = log.readNextEvent()) {
    if (event->timestamp < previous) ++backwards;
    EXPECT_GE(event->timestamp, start_us);  // wall time, Unix epoch
    previous = std::max(previous, event->timestamp);
    ++events;
  }
  EXPECT_EQ(0, backwards) << "of " << events << " events";
  EXPECT_EQ(static_cast<int>(recorder.written()), events);
  std::remove(path.c_str());
}

TEST(LogRecorder, DrainOfARecorderThatIsNotRunningTimesOut) {
  const std::string path = TempLog();
  Bus bus("memq://");
  WallClock clock;
  LogRecorder recorder(bus, clock, path);
  EXPECT_FALSE(recorder.Drain(0.05));
  std::remove(path.c_str());
}

TEST(LogRecorder, AnUnwritablePathIsAClearError) {
  Bus bus("memq://");
  WallClock clock;
  try {
    LogRecorder recorder(bus, clock, "/nonexistent-dir/x.lcm");
    FAIL() << "no error";
  } catch (const BusError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.lcm"), std::string::npos);
  }
}

}  // namespace
}  // namespace omniform::agents
