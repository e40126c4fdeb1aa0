#include "omniform/agents/log_recorder.h"

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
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

// A 640 x 480 YUYV frame of `robot` at `tick`: smooth ramps in Y, U and V
// (what a JPEG keeps well) plus a 2-pixel checker on Y (what it does not).
omniform_msgs::frame_t YuyvFrame(int robot, int64_t tick) {
  omniform_msgs::frame_t frame{};
  frame.utime = tick * 50000;
  frame.robot = robot;
  frame.tick = tick;
  frame.width = 640;
  frame.height = 480;
  frame.format = omniform_msgs::frame_t::FORMAT_YUYV;
  frame.data.resize(640 * 480 * 2);
  for (int y = 0; y < 480; ++y) {
    for (int x = 0; x < 640; ++x) {
      uint8_t* p = &frame.data[static_cast<size_t>(y * 640 + x) * 2];
      p[0] = static_cast<uint8_t>(40 + (x + y + static_cast<int>(tick)) % 160 + (((x / 2 + y / 2) % 2) ? 6 : 0));
      p[1] = static_cast<uint8_t>(x % 2 == 0 ? 90 + y / 8 : 100 + x / 10);  // U on even pixels, V on odd
    }
  }
  frame.size = static_cast<int32_t>(frame.data.size());
  return frame;
}

cv::Mat ToBgr(const omniform_msgs::frame_t& frame) {
  if (frame.format == omniform_msgs::frame_t::FORMAT_JPEG) {
    const cv::Mat bytes(1, frame.size, CV_8UC1, const_cast<uint8_t*>(frame.data.data()));
    return cv::imdecode(bytes, cv::IMREAD_COLOR);
  }
  cv::Mat bgr;
  cv::cvtColor(cv::Mat(frame.height, frame.width, CV_8UC2, const_cast<uint8_t*>(frame.data.data())), bgr,
               cv::COLOR_YUV2BGR_YUYV);
  return bgr;
}

// --log-frames jpeg (log_recorder.h): YUYV frames are written as JPEG at
// quality 90 with every other field kept, under a fifth of the raw size,
// and decode to the same picture within a few grey levels; what is not a
// raw frame — another channel, an empty frame, a JPEG frame, bytes that are
// no frame_t — is written byte for byte, and the order is the publishing order.
TEST(LogRecorder, JpegFramesAreWrittenEncodedInOrder) {
  for (const bool direct : {true, false}) {
    const std::string path = TempLog();
    Bus bus("memq://", BusOptions{direct});
    WallClock clock;
    LogRecorderParams params;
    params.frames = LogFrames::kJpeg;
    LogRecorder recorder(bus, clock, path, params);
    bus.Start();
    recorder.Start();
    constexpr int kFrames = 40;
    std::vector<omniform_msgs::frame_t> sent;
    for (int64_t tick = 0; tick < kFrames; ++tick) {
      sent.push_back(YuyvFrame(1 + static_cast<int>(tick % 3), tick));
      ASSERT_TRUE(recorder.AwaitEncoderRoom(10.0));
      ASSERT_TRUE(bus.Publish("R" + std::to_string(sent.back().robot) + ".IMAGE", sent.back()));
      ASSERT_TRUE(bus.Publish("R2.CMD", testing::Command(tick)));
    }
    omniform_msgs::frame_t empty = YuyvFrame(2, kFrames);
    empty.data.clear();
    empty.size = 0;
    ASSERT_TRUE(bus.Publish("R2.IMAGE", empty));
    omniform_msgs::frame_t jpeg = YuyvFrame(3, kFrames);
    cv::imencode(".jpg", ToBgr(jpeg), jpeg.data, {cv::IMWRITE_JPEG_QUALITY, 50});
    jpeg.size = static_cast<int32_t>(jpeg.data.size());
    jpeg.format = omniform_msgs::frame_t::FORMAT_JPEG;
    ASSERT_TRUE(bus.Publish("R3.IMAGE", jpeg));
    const std::vector<uint8_t> garbage = {1, 2, 3, 4, 5, 6, 7, 8, 9};
    ASSERT_TRUE(bus.PublishRaw("R1.IMAGE", garbage.data(), garbage.size()));
    ASSERT_TRUE(recorder.Drain(60.0));
    recorder.Stop();
    bus.Stop();
    const char* how = direct ? "direct" : "through LCM";
    EXPECT_EQ(static_cast<uint64_t>(kFrames), recorder.frames_encoded()) << how;
    EXPECT_EQ(0u, recorder.frames_written_raw()) << how;
    EXPECT_EQ(0u, recorder.dropped()) << how;

    lcm::LogFile log(path, "r");
    ASSERT_TRUE(log.good());
    int frames = 0;
    int commands = 0;
    std::vector<std::vector<uint8_t>> tail;  // the last three events
    while (const lcm::LogEvent* event = log.readNextEvent()) {
      const auto* data = static_cast<const uint8_t*>(event->data);
      tail.emplace_back(data, data + event->datalen);
      if (tail.size() > 3) tail.erase(tail.begin());
      if (event->channel == "R2.CMD") {
        omniform_msgs::command_t command;
        ASSERT_EQ(messages::DecodeStatus::kOk,
                  messages::GuardedDecode(event->data, static_cast<size_t>(event->datalen), &command));
        EXPECT_EQ(commands, command.seq) << how << ": a command after frame " << frames;
        ++commands;
        continue;
      }
      if (frames >= kFrames) continue;
      omniform_msgs::frame_t got;
      ASSERT_EQ(messages::DecodeStatus::kOk,
                messages::GuardedDecode(event->data, static_cast<size_t>(event->datalen), &got));
      const omniform_msgs::frame_t& want = sent[static_cast<size_t>(frames)];
      EXPECT_EQ("R" + std::to_string(want.robot) + ".IMAGE", event->channel);
      EXPECT_TRUE(got.format == omniform_msgs::frame_t::FORMAT_JPEG) << int{got.format};
      EXPECT_EQ(want.tick, got.tick);
      EXPECT_EQ(want.utime, got.utime);
      EXPECT_EQ(want.robot, got.robot);
      EXPECT_EQ(640, got.width);
      EXPECT_EQ(480, got.height);
      EXPECT_LT(got.size * 5, want.size) << how << ": frame " << frames;
      const cv::Mat decoded = ToBgr(got);
      ASSERT_EQ(decoded.size(), cv::Size(640, 480));
      cv::Mat difference;
      cv::absdiff(decoded, ToBgr(want), difference);
      const cv::Scalar mean = cv::mean(difference);
      EXPECT_LT(std::max({mean[0], mean[1], mean[2]}), 4.0) << how << ": frame " << frames;
      ++frames;
    }
    EXPECT_EQ(kFrames, frames) << how;
    EXPECT_EQ(kFrames, commands) << how;
    ASSERT_EQ(3u, tail.size());
    const auto encoded_as = [](const omniform_msgs::frame_t& frame) {
      std::vector<uint8_t> bytes(static_cast<size_t>(frame.getEncodedSize()));
      frame.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
      return bytes;
    };
    EXPECT_EQ(encoded_as(empty), tail[0]) << how << ": the empty frame as published";
    EXPECT_EQ(encoded_as(jpeg), tail[1]) << how << ": the JPEG frame as published";
    EXPECT_EQ(garbage, tail[2]) << how << ": bytes that are no frame, as published";
    std::remove(path.c_str());
  }
}

// A producer that does not wait (a real-time run) and outpaces the encoders:
// beyond kMaxFramesInHand frames in hand a frame goes into the log raw,
// counted, rather than the mailbox filling; every frame is in the log, in order.
// The frames are all in the recorder's mailbox before it starts, and they are
// noise (the costliest picture to encode, about ten times the smooth test
// frame), so that the producer outpaces the one encoder whatever the threads'
// speeds: under ThreadSanitizer the instrumented publisher and recorder are
// slower than the uninstrumented JPEG encoder, and smooth frames published
// one by one never piled up.
TEST(LogRecorder, FramesBeyondWhatTheEncodersHoldAreLoggedRaw) {
  const std::string path = TempLog();
  Bus bus("memq://");
  WallClock clock;
  LogRecorderParams params;
  params.frames = LogFrames::kJpeg;
  params.encoder_threads = 1;
  LogRecorder recorder(bus, clock, path, params);
  bus.Start();
  constexpr int kFrames = 120;
  static_assert(kFrames < static_cast<int>(LogRecorder::kMaxQueued), "the mailbox holds every frame");
  omniform_msgs::frame_t frame = YuyvFrame(1, 0);
  uint32_t state = 12345;  // a fixed linear congruential sequence: the same noise every run
  for (uint8_t& byte : frame.data) {
    state = state * 1664525u + 1013904223u;
    byte = static_cast<uint8_t>(state >> 24);
  }
  for (int64_t tick = 0; tick < kFrames; ++tick) {
    omniform_msgs::frame_t next = frame;
    next.tick = tick;
    ASSERT_TRUE(bus.Publish("R1.IMAGE", next));
  }
  recorder.Start();
  ASSERT_TRUE(recorder.Drain(60.0));
  recorder.Stop();
  bus.Stop();
  EXPECT_EQ(0u, recorder.dropped());
  EXPECT_GT(recorder.frames_written_raw(), 0u) << "120 frames published at once, one encoder";
  EXPECT_GE(recorder.frames_encoded(), LogRecorder::kMaxFramesInHand);
  EXPECT_EQ(static_cast<uint64_t>(kFrames), recorder.frames_encoded() + recorder.frames_written_raw());
  lcm::LogFile log(path, "r");
  int64_t tick = 0;
  uint64_t raw = 0;
  while (const lcm::LogEvent* event = log.readNextEvent()) {
    omniform_msgs::frame_t got;
    ASSERT_EQ(messages::DecodeStatus::kOk,
              messages::GuardedDecode(event->data, static_cast<size_t>(event->datalen), &got));
    EXPECT_EQ(tick++, got.tick);
    raw += got.format == omniform_msgs::frame_t::FORMAT_YUYV ? 1 : 0;
  }
  EXPECT_EQ(kFrames, tick);
  EXPECT_EQ(recorder.frames_written_raw(), raw);
  std::remove(path.c_str());
}

// The queue bound (log_recorder.h): a recorder that cannot keep up (here:
// not started while the messages come) keeps the newest kMaxQueued, drops
// the oldest and counts them; what it keeps is written in order.
TEST(LogRecorder, AFullQueueDropsTheOldestAndCountsThem) {
  const std::string path = TempLog();
  Bus bus("memq://");
  WallClock clock;
  LogRecorder recorder(bus, clock, path);
  bus.Start();
  constexpr int64_t kExtra = 100;
  const int64_t total = static_cast<int64_t>(LogRecorder::kMaxQueued) + kExtra;
  for (int64_t i = 0; i < total; ++i) ASSERT_TRUE(bus.Publish("R2.CMD", testing::Command(i)));
  EXPECT_EQ(static_cast<uint64_t>(kExtra), recorder.dropped());
  recorder.Start();
  ASSERT_TRUE(recorder.Drain(30.0));
  recorder.Stop();
  bus.Stop();
  EXPECT_EQ(static_cast<uint64_t>(LogRecorder::kMaxQueued), recorder.written());
  lcm::LogFile log(path, "r");
  int64_t expected = kExtra;  // the oldest kExtra went
  while (const lcm::LogEvent* event = log.readNextEvent()) {
    omniform_msgs::command_t command;
    ASSERT_EQ(messages::DecodeStatus::kOk,
              messages::GuardedDecode(event->data, static_cast<size_t>(event->datalen), &command));
    ASSERT_EQ(expected++, command.seq);
  }
  EXPECT_EQ(total, expected);
  std::remove(path.c_str());
}

TEST(LogRecorder, OutOfRangeJpegSettingsAreRefused) {
  const std::string path = TempLog();
  Bus bus("memq://");
  WallClock clock;
  for (const int quality : {0, 101, -5}) {
    LogRecorderParams params;
    params.frames = LogFrames::kJpeg;
    params.jpeg_quality = quality;
    try {
      LogRecorder recorder(bus, clock, path, params);
      ADD_FAILURE() << "quality " << quality << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("jpeg_quality must be in [1, 100], got " + std::to_string(quality)),
                std::string::npos)
          << e.what();
    }
  }
  LogRecorderParams threads;
  threads.encoder_threads = 0;
  EXPECT_THROW(LogRecorder(bus, clock, path, threads), std::invalid_argument);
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
