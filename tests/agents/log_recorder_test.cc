#include "omniform/agents/log_recorder.h"

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "agents/test_util.h"
#include "omniform/agents/clock.h"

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
