#include "omniform/bridge/truck_protocol.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace omniform::bridge {
namespace {

std::vector<DecodedFrame> FeedAll(TruckFrameDecoder& decoder, const std::vector<uint8_t>& bytes) {
  std::vector<DecodedFrame> out;
  decoder.Feed(bytes.data(), bytes.size(), &out);
  return out;
}

std::vector<uint8_t> Bytes(const FrameBytes& frame) { return {frame.begin(), frame.end()}; }

TEST(TruckProtocol, Crc8IsSmbusCrc) {
  // The catalogued check value of CRC-8/SMBUS (poly 0x07, init 0): a truck's
  // firmware written from the header's description computes the same.
  const uint8_t text[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(Crc8(text, sizeof text), 0xF4);
  EXPECT_EQ(Crc8(text, 0), 0x00);
}

TEST(TruckProtocol, CommandFrameLayoutIsTheDocumentedOne) {
  const FrameBytes bytes = EncodeCommandFrame({7, -3, 100, kFlagSaturated});
  EXPECT_EQ(bytes[0], kStartByte);
  EXPECT_EQ(bytes[1], kCommandFrame);
  EXPECT_EQ(bytes[2], 7);
  EXPECT_EQ(bytes[3], 0xFD);  // −3 in two's complement
  EXPECT_EQ(bytes[4], 100);
  EXPECT_EQ(bytes[5], kFlagSaturated);
  EXPECT_EQ(bytes[6], Crc8(bytes.data() + 1, 5));
}

TEST(TruckProtocol, CommandFramesRoundTrip) {
  for (int throttle : {-127, -1, 0, 1, 60, 127}) {
    for (int steering : {-127, -48, 0, 49, 127}) {
      TruckFrameDecoder decoder;
      const CommandFrame sent{static_cast<uint8_t>(throttle & 0xFF), throttle, steering, kFlagStop | kFlagWatchdog};
      const auto frames = FeedAll(decoder, Bytes(EncodeCommandFrame(sent)));
      ASSERT_EQ(frames.size(), 1u);
      EXPECT_EQ(frames[0].kind, FrameKind::kCommand);
      EXPECT_EQ(frames[0].command.seq, sent.seq);
      EXPECT_EQ(frames[0].command.throttle, throttle);
      EXPECT_EQ(frames[0].command.steering, steering);
      EXPECT_EQ(frames[0].command.flags, sent.flags);
    }
  }
}

TEST(TruckProtocol, OutOfRangeCommandsAreClampedNeverWrapped) {
  TruckFrameDecoder decoder;
  const auto frames = FeedAll(decoder, Bytes(EncodeCommandFrame({0, 300, -128, 0})));
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].command.throttle, 127);   // not 300 mod 256 = 44
  EXPECT_EQ(frames[0].command.steering, -127);  // −128 is never on the wire
}

TEST(TruckProtocol, StatusFramesRoundTrip) {
  TruckFrameDecoder decoder;
  const auto frames = FeedAll(decoder, Bytes(EncodeStatusFrame({42, kTruckRadioUp, 72})));
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].kind, FrameKind::kStatus);
  EXPECT_EQ(frames[0].status.seq, 42);
  EXPECT_EQ(frames[0].status.truck_flags, kTruckRadioUp);
  EXPECT_EQ(frames[0].status.battery_decivolts, 72);
}

TEST(TruckProtocol, EveryCorruptedByteIsRejectedByTheChecksum) {
  // CRC-8 detects every single-bit error: flip each bit of bytes 1..6 in turn.
  const FrameBytes good = EncodeStatusFrame({5, 1, 80});
  for (size_t byte = 1; byte < kFrameSize; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      FrameBytes bad = good;
      bad[byte] = static_cast<uint8_t>(bad[byte] ^ (1u << bit));
      TruckFrameDecoder decoder;
      EXPECT_TRUE(FeedAll(decoder, Bytes(bad)).empty()) << "byte " << byte << " bit " << bit;
      EXPECT_GE(decoder.counters().malformed() + decoder.counters().skipped_bytes, 1u);
    }
  }
}

TEST(TruckProtocol, GarbageAndBadFramesAreSkippedAndCounted) {
  TruckFrameDecoder decoder;
  std::vector<uint8_t> stream = {0x00, 0x11, 0x22, 0x33, 0x44};  // 5 bytes of line noise
  FrameBytes bad = EncodeStatusFrame({7, 2, 72});
  bad[6] ^= 0xFF;  // a wrong CRC; none of bytes 1..6 is a start byte
  stream.insert(stream.end(), bad.begin(), bad.end());
  const FrameBytes good = EncodeStatusFrame({8, 2, 71});
  stream.insert(stream.end(), good.begin(), good.end());
  const auto frames = FeedAll(decoder, stream);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].status.seq, 8);
  EXPECT_EQ(decoder.counters().bad_checksum, 1u);
  EXPECT_EQ(decoder.counters().skipped_bytes, 5u + 6u);  // the noise, then the bad frame after its start byte
  EXPECT_EQ(decoder.counters().frames, 1u);
}

TEST(TruckProtocol, AFrameStartingInsideABadOneIsFound) {
  // A stray start byte just before a real frame: 0xA5 + the first 6 bytes of
  // the real frame fail the CRC; only the stray byte may be dropped.
  TruckFrameDecoder decoder;
  std::vector<uint8_t> stream = {kStartByte};
  const FrameBytes good = EncodeCommandFrame({3, 20, -20, 0});
  stream.insert(stream.end(), good.begin(), good.end());
  const auto frames = FeedAll(decoder, stream);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].command.throttle, 20);
  EXPECT_EQ(decoder.counters().bad_checksum + decoder.counters().bad_type, 1u);
}

TEST(TruckProtocol, UnknownTypeWithAValidChecksumIsCounted) {
  FrameBytes frame = {kStartByte, 0x42, 0, 0, 0, 0, 0};
  frame[6] = Crc8(frame.data() + 1, 5);
  TruckFrameDecoder decoder;
  EXPECT_TRUE(FeedAll(decoder, Bytes(frame)).empty());
  EXPECT_EQ(decoder.counters().bad_type, 1u);
}

TEST(TruckProtocol, PartialFramesWaitForTheirRest) {
  TruckFrameDecoder decoder;
  const FrameBytes good = EncodeStatusFrame({9, 0, 0});
  std::vector<DecodedFrame> out;
  decoder.Feed(good.data(), 3, &out);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(decoder.pending(), 3u);
  decoder.Feed(good.data() + 3, kFrameSize - 3, &out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].status.seq, 9);
  EXPECT_EQ(decoder.pending(), 0u);
  // Reset() forgets (and counts) an unfinished frame.
  decoder.Feed(good.data(), 4, &out);
  decoder.Reset();
  EXPECT_EQ(decoder.counters().dropped_partial, 1u);
  decoder.Feed(good.data() + 4, kFrameSize - 4, &out);
  EXPECT_EQ(out.size(), 1u);
}

TEST(TruckProtocol, RandomBytesNeverCrashAndNeverGrowTheBuffer) {
  std::mt19937 random(7);
  std::uniform_int_distribution<int> byte(0, 255);
  TruckFrameDecoder decoder;
  std::vector<DecodedFrame> out;
  const FrameBytes good = EncodeStatusFrame({1, 1, 1});
  size_t goods = 0;
  for (int i = 0; i < 20000; ++i) {
    std::vector<uint8_t> chunk(static_cast<size_t>(1 + byte(random) % 16));
    for (uint8_t& b : chunk) b = static_cast<uint8_t>(byte(random));
    if (i % 100 == 0) {
      chunk.insert(chunk.end(), good.begin(), good.end());
      ++goods;
    }
    decoder.Feed(chunk.data(), chunk.size(), &out);
    ASSERT_LT(decoder.pending(), kFrameSize);
  }
  // The embedded good frames are found (a random prefix can swallow one only
  // if it ends in a start byte that begins a valid frame — never with a CRC
  // over random bytes in practice; allow a few to be lost to that).
  size_t found = 0;
  for (const DecodedFrame& f : out) found += f.kind == FrameKind::kStatus && f.status.seq == 1 ? 1 : 0;
  EXPECT_GE(found, goods - 5);
}

}  // namespace
}  // namespace omniform::bridge
