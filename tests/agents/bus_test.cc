#include "omniform/agents/bus.h"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <random>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "agents/test_util.h"
#include "omniform/messages/messages.h"

namespace omniform::agents {
namespace {

using omniform::testing::Command;
using omniform::testing::WaitFor;
using omniform_msgs::command_t;

// Drains a mailbox on a thread of its own, as a live object would.
class Drainer {
 public:
  Drainer() : thread_([this] {
      Mailbox::Item item;
      while (mailbox->Wait(&item, std::nullopt) != Mailbox::WaitResult::kClosed) {
        if (item.run) item.run();
        item.run = nullptr;
      }
    }) {}
  ~Drainer() {
    mailbox->Close();
    thread_.join();
  }
  std::shared_ptr<Mailbox> mailbox = std::make_shared<Mailbox>();

 private:
  std::thread thread_;
};

// Every behaviour holds for both in-process paths: direct delivery (the
// default for memq://) and through LCM's memq provider and the dispatch
// thread (as udpm:// delivers).
class BusTest : public ::testing::TestWithParam<bool> {
 protected:
  static BusOptions Options() { return BusOptions{GetParam()}; }
};

TEST(Bus, RejectsAnUnknownUrlWithAClearError) {
  try {
    Bus bus("nonsense://here");
    FAIL() << "no error";
  } catch (const BusError& e) {
    EXPECT_NE(std::string(e.what()).find("nonsense://here"), std::string::npos);
  }
}

TEST_P(BusTest, PreservesPerChannelOrder) {
  Bus bus("memq://", Options());
  Drainer drainer;
  std::mutex mutex;
  std::vector<int64_t> a, b;
  bus.Subscribe<command_t>("A", drainer.mailbox, [&](const command_t& c) {
    std::lock_guard lock(mutex);
    a.push_back(c.seq);
  });
  bus.Subscribe<command_t>("B", drainer.mailbox, [&](const command_t& c) {
    std::lock_guard lock(mutex);
    b.push_back(c.seq);
  });
  bus.Start();
  constexpr int kCount = 20000;
  std::thread other([&] {
    for (int i = 0; i < kCount; ++i) bus.Publish("B", Command(i));
  });
  for (int i = 0; i < kCount; ++i) bus.Publish("A", Command(i));
  other.join();
  ASSERT_TRUE(WaitFor([&] {
    std::lock_guard lock(mutex);
    return a.size() == kCount && b.size() == kCount;
  }));
  for (int i = 0; i < kCount; ++i) {
    ASSERT_EQ(i, a[static_cast<size_t>(i)]);
    ASSERT_EQ(i, b[static_cast<size_t>(i)]);
  }
}

TEST_P(BusTest, DecodesOnceForEverySubscriberOfAType) {
  Bus bus("memq://", Options());
  Drainer first, second;
  std::atomic<const command_t*> seen_first{nullptr}, seen_second{nullptr};
  std::atomic<int> frames{0};
  bus.Subscribe<command_t>("R2.CMD", first.mailbox, [&](const command_t& c) { seen_first = &c; });
  bus.Subscribe<command_t>("R2.CMD", second.mailbox, [&](const command_t& c) { seen_second = &c; });
  bus.Subscribe<omniform_msgs::frame_t>("R2.CMD", second.mailbox,
                                        [&](const omniform_msgs::frame_t&) { ++frames; });
  bus.Start();
  bus.Publish("R2.CMD", Command(5));
  ASSERT_TRUE(WaitFor([&] { return seen_first && seen_second; }));
  // One decoded object, shared, not one copy per subscriber.
  EXPECT_EQ(seen_first.load(), seen_second.load());
  // The frame_t subscriber on the same channel is a different type: its
  // decode is refused by fingerprint and counted, never delivered.
  ASSERT_TRUE(WaitFor([&] { return bus.decode_counters().Get("R2.CMD").rejected() == 1; }));
  EXPECT_EQ(0, frames.load());
  EXPECT_EQ(1u, bus.decode_counters().Get("R2.CMD").accepted);
}

// The message pool reuses decoded messages; lcm-gen's decode() leaves an
// array alone when its count is 0, so without a reset an empty frame (the
// renderer's "dropped" one) would arrive with the previous frame's pixels,
// and detections with none would carry the last ones.
TEST_P(BusTest, ARecycledMessageCarriesNothingOfThePreviousOne) {
  Bus bus("memq://", Options());
  Drainer drainer;
  std::mutex mutex;
  std::vector<std::pair<int32_t, size_t>> frames;  // (size, data.size()) as delivered
  std::vector<std::pair<int32_t, size_t>> detections;
  bus.Subscribe<omniform_msgs::frame_t>("R1.IMAGE", drainer.mailbox, [&](const omniform_msgs::frame_t& f) {
    std::lock_guard lock(mutex);
    frames.emplace_back(f.size, f.data.size());
  });
  bus.Subscribe<omniform_msgs::detections_t>("R1.DETECTIONS", drainer.mailbox,
                                             [&](const omniform_msgs::detections_t& d) {
                                               std::lock_guard lock(mutex);
                                               detections.emplace_back(d.num_detections, d.detections.size());
                                             });
  bus.Start();
  for (int i = 0; i < 20; ++i) {
    omniform_msgs::frame_t frame{};
    frame.size = i % 2 == 0 ? 1000 : 0;
    frame.data.assign(static_cast<size_t>(frame.size), 7);
    bus.Publish("R1.IMAGE", frame);
    omniform_msgs::detections_t d{};
    d.num_detections = i % 2 == 0 ? 2 : 0;
    d.detections.resize(static_cast<size_t>(d.num_detections));
    bus.Publish("R1.DETECTIONS", d);
    // One at a time, so that the pool hands the same message back.
    ASSERT_TRUE(WaitFor([&] {
      std::lock_guard lock(mutex);
      return frames.size() == static_cast<size_t>(i + 1) && detections.size() == static_cast<size_t>(i + 1);
    }));
  }
  for (const auto& [size, stored] : frames) EXPECT_EQ(static_cast<size_t>(size), stored);
  for (const auto& [count, stored] : detections) EXPECT_EQ(static_cast<size_t>(count), stored);
}

TEST_P(BusTest, CountsAndDropsMalformedBytesPerChannel) {
  Bus bus("memq://", Options());
  Drainer drainer;
  std::atomic<int> delivered{0};
  bus.Subscribe<command_t>("R1.CMD", drainer.mailbox, [&](const command_t&) { ++delivered; });
  bus.Start();
  std::vector<uint8_t> bytes(static_cast<size_t>(Command(1).getEncodedSize()));
  Command(1).encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  bus.PublishRaw("R1.CMD", bytes.data(), bytes.size() - 3);  // truncated
  bytes[0] ^= 0xff;
  bus.PublishRaw("R1.CMD", bytes.data(), bytes.size());      // wrong fingerprint
  bus.Publish("R1.CMD", Command(2));                          // good
  ASSERT_TRUE(WaitFor([&] { return delivered.load() == 1; }));
  ASSERT_TRUE(WaitFor([&] { return bus.decode_counters().Get("R1.CMD").rejected() == 2; }));
  const auto counts = bus.decode_counters().Get("R1.CMD");
  EXPECT_EQ(1u, counts.by_status[static_cast<size_t>(messages::DecodeStatus::kTruncated)]);
  EXPECT_EQ(1u, counts.by_status[static_cast<size_t>(messages::DecodeStatus::kWrongFingerprint)]);
}

TEST_P(BusTest, BoundedSubscriptionKeepsTheNewest) {
  Bus bus("memq://", Options());
  auto mailbox = std::make_shared<Mailbox>();  // nobody drains it until the end
  std::vector<int64_t> got;
  bus.Subscribe<command_t>("R1.IMAGE", mailbox, [&](const command_t& c) { got.push_back(c.seq); },
                           SubscribeOptions{2});
  bus.Start();
  for (int i = 0; i < 10; ++i) bus.Publish("R1.IMAGE", Command(i));
  ASSERT_TRUE(WaitFor([&] { return bus.dropped() == 8; }));
  Mailbox::Item item;
  while (mailbox->size() > 0 && mailbox->Wait(&item, std::nullopt) == Mailbox::WaitResult::kItem) {
    item.run();
  }
  EXPECT_EQ((std::vector<int64_t>{8, 9}), got);
}

TEST_P(BusTest, RawSubscriptionSeesEveryChannelUndecoded) {
  Bus bus("memq://", Options());
  Drainer drainer;
  std::mutex mutex;
  std::vector<std::string> channels;
  size_t last_size = 0;
  bus.SubscribeRaw(".*", drainer.mailbox, [&](const RawMessage& m) {
    std::lock_guard lock(mutex);
    channels.push_back(m.channel);
    last_size = m.bytes->size();
  });
  bus.Start();
  bus.Publish("R1.CMD", Command(1));
  const uint8_t junk[3] = {1, 2, 3};
  bus.PublishRaw("TEAM.JUNK", junk, 3);
  ASSERT_TRUE(WaitFor([&] {
    std::lock_guard lock(mutex);
    return channels.size() == 2;
  }));
  EXPECT_EQ("R1.CMD", channels[0]);
  EXPECT_EQ("TEAM.JUNK", channels[1]);
  EXPECT_EQ(3u, last_size);
}

TEST_P(BusTest, UnsubscribedHandlersGetNothingNew) {
  Bus bus("memq://", Options());
  Drainer drainer;
  std::atomic<int> delivered{0};
  const auto id = bus.Subscribe<command_t>("X", drainer.mailbox, [&](const command_t&) { ++delivered; });
  bus.Start();
  bus.Publish("X", Command(1));
  ASSERT_TRUE(WaitFor([&] { return delivered.load() == 1; }));
  bus.Unsubscribe(id);
  bus.Publish("X", Command(2));
  bus.Publish("X", Command(3));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(1, delivered.load());
}

TEST_P(BusTest, SimClockMessagesDriveTheSimulatedClock) {
  Bus bus("memq://", Options());
  SimulatedClock clock;
  bus.DriveClock(&clock);
  bus.Start();
  omniform_msgs::sim_clock_t tick{};
  tick.utime = 50000;
  tick.tick = 1;
  bus.Publish(messages::kSimClockChannel, tick);
  ASSERT_TRUE(WaitFor([&] { return clock.NowMicros() == 50000; }));
  tick.utime = 10000;  // late or replayed: ignored
  bus.Publish(messages::kSimClockChannel, tick);
  const uint8_t junk[5] = {0, 0, 0, 0, 1};
  bus.PublishRaw(messages::kSimClockChannel, junk, 5);
  tick.utime = 100000;
  bus.Publish(messages::kSimClockChannel, tick);
  ASSERT_TRUE(WaitFor([&] { return clock.NowMicros() == 100000; }));
  EXPECT_EQ(1u, bus.decode_counters().Get("SIM.CLOCK (clock)").rejected());
}

TEST_P(BusTest, StopsPromptly) {
  Bus bus("memq://", Options());
  bus.Start();
  const auto start = std::chrono::steady_clock::now();
  bus.Stop();
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(500));
  bus.Stop();  // idempotent
}

// A message the publisher hands over whole reaches in-process subscribers
// as that object (no copy of a camera frame); through LCM as an equal copy.
// The log's raw bytes are its encoding either way.
TEST_P(BusTest, ASharedMessageIsDeliveredAsItselfInProcess) {
  Bus bus("memq://", Options());
  Drainer drainer;
  std::atomic<const omniform_msgs::frame_t*> seen{nullptr};
  std::atomic<size_t> seen_bytes{0};
  std::shared_ptr<const std::vector<uint8_t>> raw_bytes;
  std::mutex mutex;
  bus.Subscribe<omniform_msgs::frame_t>("R1.IMAGE", drainer.mailbox, [&](const omniform_msgs::frame_t& f) {
    seen_bytes = f.data.size();
    seen = &f;
  });
  bus.SubscribeRaw("R1.IMAGE", drainer.mailbox, [&](const RawMessage& m) {
    std::lock_guard lock(mutex);
    raw_bytes = m.bytes;
  });
  bus.Start();
  auto frame = std::make_shared<omniform_msgs::frame_t>();
  frame->width = 4;
  frame->height = 2;
  frame->format = omniform_msgs::frame_t::FORMAT_YUYV;
  frame->data.assign(16, 9);
  frame->size = 16;
  ASSERT_TRUE(bus.Publish("R1.IMAGE", std::shared_ptr<const omniform_msgs::frame_t>(frame)));
  ASSERT_TRUE(WaitFor([&] {
    std::lock_guard lock(mutex);
    return seen.load() != nullptr && raw_bytes != nullptr;
  }));
  EXPECT_EQ(16u, seen_bytes.load());
  EXPECT_EQ(GetParam(), seen.load() == frame.get());
  std::vector<uint8_t> expected(static_cast<size_t>(frame->getEncodedSize()));
  frame->encode(expected.data(), 0, static_cast<int>(expected.size()));
  std::lock_guard lock(mutex);
  EXPECT_EQ(expected, *raw_bytes);
}

TEST_P(BusTest, NothingIsDeliveredAfterStop) {
  Bus bus("memq://", Options());
  Drainer drainer;
  std::atomic<int> delivered{0};
  bus.Subscribe<command_t>("X", drainer.mailbox, [&](const command_t&) { ++delivered; });
  bus.Start();
  bus.Publish("X", Command(1));
  ASSERT_TRUE(WaitFor([&] { return delivered.load() == 1; }));
  bus.Stop();
  bus.Publish("X", Command(2));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(1, delivered.load());
}

TEST_P(BusTest, DirectDeliveryIsTheDefaultInProcessOnly) {
  EXPECT_TRUE(Bus("memq://").direct());
  EXPECT_EQ(GetParam(), Bus("memq://", Options()).direct());
}

// In-process delivery finds a channel's subscribers without a regex match
// per pattern when the pattern is a plain name ('.' any one character but a
// line break): on random patterns, plain and not, and random channels
// (line breaks too), each subscription gets exactly the channels
// std::regex_match says its pattern matches, as often as it matches.
TEST(Bus, DirectDeliveryReachesExactlyThePatternsThatMatchTheChannel) {
  std::mt19937 rng(5);
  const std::string plain_letters = "R12.Cx_-";
  const std::string channel_letters = "R12.Cx_-\n\r";
  const auto random_string = [&](const std::string& letters, int longest) {
    std::string text(std::uniform_int_distribution<size_t>(1, static_cast<size_t>(longest))(rng), ' ');
    for (char& c : text) c = letters[std::uniform_int_distribution<size_t>(0, letters.size() - 1)(rng)];
    return text;
  };
  std::vector<std::string> patterns = {"R[12]+\\.C", "R.*", "(R1|C)x?", "..", "R1.C", "R1\\.C", "[^R]*"};
  while (patterns.size() < 200) patterns.push_back(random_string(plain_letters, 4));
  std::vector<std::string> channels = {"R1.C", "R1xC", "R1\nC", "R12.C", "Cx", "..", "\n\n"};
  while (channels.size() < 400) channels.push_back(random_string(channel_letters, 4));

  Bus bus("memq://", BusOptions{true});
  Drainer drainer;
  std::vector<std::atomic<int>> received(patterns.size());
  for (size_t p = 0; p < patterns.size(); ++p) {
    bus.Subscribe<command_t>(patterns[p], drainer.mailbox, [&received, p](const command_t&) { ++received[p]; });
  }
  bus.Start();
  std::vector<int> expected(patterns.size(), 0);
  int total = 0;
  for (const std::string& channel : channels) {
    bus.Publish(channel, Command(1));
    for (size_t p = 0; p < patterns.size(); ++p) {
      if (std::regex_match(channel, std::regex(patterns[p], std::regex::ECMAScript))) ++expected[p], ++total;
    }
  }
  ASSERT_GT(total, 300) << "the channels match many patterns";
  ASSERT_TRUE(WaitFor([&] {
    int sum = 0;
    for (const auto& r : received) sum += r.load();
    return sum >= total;
  }));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // nothing more comes
  for (size_t p = 0; p < patterns.size(); ++p) EXPECT_EQ(expected[p], received[p].load()) << "'" << patterns[p] << "'";
}

INSTANTIATE_TEST_SUITE_P(Paths, BusTest, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& param) { return param.param ? "Direct" : "ThroughLcm"; });

}  // namespace
}  // namespace omniform::agents
