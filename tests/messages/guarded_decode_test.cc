// Hand-made malicious buffers against the one guarded decode path, each
// case one of the LCM 1.3.1 decoder bugs named in lcm_schema.h.
#include "omniform/messages/guarded_decode.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "messages/sample_messages.h"

namespace omniform::messages {
namespace {

using omniform::testing::Encode;
using omniform::testing::Sample;
using omniform::testing::WireWriter;
using omniform_test::probe_outer_t;

class GuardedDecodeTest : public ::testing::Test {
 protected:
  void SetUp() override { omniform::testing::RegisterProbeSchema(); }

  // A probe buffer written field by field, so that each test can lie in one place.
  static WireWriter ProbeHeader(int32_t num_values) {
    WireWriter w;
    w.I64(probe_outer_t::getHash()).I64(42).I32(num_values);
    return w;
  }
  static void ProbeTail(WireWriter& w) {
    w.I32(0);                 // num_inner
    w.I8(1).I8(1).I64(0);     // rows, cols, grid[0][0]
    w.Raw({1, 2, 3, 4});      // blob
  }
};

TEST_F(GuardedDecodeTest, AcceptsEveryWellFormedSample) {
  const probe_outer_t probe = Sample<probe_outer_t>();
  const std::vector<uint8_t> bytes = Encode(probe);
  probe_outer_t out;
  ASSERT_EQ(DecodeStatus::kOk, GuardedDecode(bytes.data(), bytes.size(), &out));
  EXPECT_EQ(out.values, probe.values);
  EXPECT_EQ(out.label, "probe");
  EXPECT_EQ(out.inner[0].names[1], "bc");
  EXPECT_EQ(out.grid[1][2], 6.0);
  EXPECT_EQ(Encode(out), bytes);

  const auto mode = Sample<omniform_msgs::mode_t>();
  const std::vector<uint8_t> mode_bytes = Encode(mode);
  omniform_msgs::mode_t mode_out;
  ASSERT_EQ(DecodeStatus::kOk, GuardedDecode(mode_bytes.data(), mode_bytes.size(), &mode_out));
  EXPECT_EQ(mode_out.guard, mode.guard);
}

TEST_F(GuardedDecodeTest, HandWrittenWireFormatMatchesLcmGen) {
  // Guards the tests below: the writer produces exactly what lcm-gen's encoder does.
  WireWriter w = ProbeHeader(1);
  w.I64(7).String("x");
  ProbeTail(w);
  probe_outer_t expected;
  expected.utime = 42;
  expected.num_values = 1;
  expected.values = {7};
  expected.label = "x";
  expected.num_inner = 0;
  expected.rows = 1;
  expected.cols = 1;
  expected.grid = {{0.0}};
  for (int i = 0; i < 4; ++i) expected.blob[i] = static_cast<uint8_t>(i + 1);
  EXPECT_EQ(w.bytes(), Encode(expected));
}

TEST_F(GuardedDecodeTest, RejectsEveryTruncation) {
  const std::vector<uint8_t> bytes = Encode(Sample<probe_outer_t>());
  for (size_t n = 0; n < bytes.size(); ++n) {
    probe_outer_t out;
    const DecodeStatus status = GuardedDecode(bytes.data(), n, &out);
    EXPECT_TRUE(status == DecodeStatus::kTruncated || status == DecodeStatus::kBadLength)
        << "prefix of " << n << " bytes: " << ToString(status);
  }
  probe_outer_t out;
  EXPECT_EQ(DecodeStatus::kTruncated, GuardedDecode(nullptr, 0, &out));
}

TEST_F(GuardedDecodeTest, RejectsWrongFingerprint) {
  std::vector<uint8_t> bytes = Encode(Sample<omniform_msgs::command_t>());
  omniform_msgs::mode_t as_mode;
  EXPECT_EQ(DecodeStatus::kWrongFingerprint, GuardedDecode(bytes.data(), bytes.size(), &as_mode));
  bytes[3] ^= 0x10;
  omniform_msgs::command_t as_command;
  EXPECT_EQ(DecodeStatus::kWrongFingerprint, GuardedDecode(bytes.data(), bytes.size(), &as_command));
}

TEST_F(GuardedDecodeTest, RejectsStringLengthZeroThatLcmGenThrowsOn) {
  WireWriter w = ProbeHeader(0);
  w.I32(0);  // label length 0: lcm-gen calls assign(p, -1)
  ProbeTail(w);
  const std::vector<uint8_t>& bytes = w.bytes();
  probe_outer_t raw;
  EXPECT_THROW(raw.decode(bytes.data(), 0, static_cast<int>(bytes.size())), std::length_error);
  probe_outer_t out;
  EXPECT_EQ(DecodeStatus::kBadLength, GuardedDecode(bytes.data(), bytes.size(), &out));
}

TEST_F(GuardedDecodeTest, RejectsNegativeAndOversizedStringLengths) {
  for (int32_t length : {-1, -7, INT32_MIN, 1000, INT32_MAX}) {
    WireWriter w = ProbeHeader(0);
    w.I32(length).Raw({'a', 0});
    ProbeTail(w);
    probe_outer_t out;
    EXPECT_EQ(DecodeStatus::kBadLength, GuardedDecode(w.bytes().data(), w.bytes().size(), &out))
        << "string length " << length;
  }
}

TEST_F(GuardedDecodeTest, RejectsNegativeArrayLengthThatLcmGenThrowsOn) {
  WireWriter w = ProbeHeader(-5);
  w.String("x");
  ProbeTail(w);
  const std::vector<uint8_t>& bytes = w.bytes();
  probe_outer_t raw;
  EXPECT_THROW(raw.decode(bytes.data(), 0, static_cast<int>(bytes.size())), std::length_error);
  probe_outer_t out;
  EXPECT_EQ(DecodeStatus::kBadLength, GuardedDecode(bytes.data(), bytes.size(), &out));
}

TEST_F(GuardedDecodeTest, RejectsHugeInt64ArrayLengthThatOverflowsLcmGenSizeCheck) {
  // __int64_t_decode_array computes 8 * elements in an int: for 2^29 + 1
  // elements that wraps to 8, passes `maxlen < total_size`, and the decoder
  // then reads 4 GiB past a buffer of a few bytes. (Not run raw: it would.)
  constexpr int32_t kElements = (1 << 29) + 1;
  EXPECT_EQ(8, static_cast<int32_t>(8u * static_cast<uint32_t>(kElements)));
  WireWriter w = ProbeHeader(kElements);
  w.I64(1).String("x");
  ProbeTail(w);
  probe_outer_t out;
  EXPECT_EQ(DecodeStatus::kBadLength, GuardedDecode(w.bytes().data(), w.bytes().size(), &out));
  for (int32_t n : {INT32_MAX, 1 << 28, 3}) {
    WireWriter v = ProbeHeader(n);
    v.I64(1);
    EXPECT_NE(DecodeStatus::kOk, GuardedDecode(v.bytes().data(), v.bytes().size(), &out)) << n;
  }
}

TEST_F(GuardedDecodeTest, RejectsNegativeDimensionOfNestedAndTwoDimensionalArrays) {
  // team_pose_t: int16 num_robots = -1 sizes both poses[] and visible[][].
  WireWriter w;
  w.I64(omniform_msgs::team_pose_t::getHash()).I64(1).I64(2).I8(1).I64(0).I16(-1);
  omniform_msgs::team_pose_t raw;
  EXPECT_THROW(raw.decode(w.bytes().data(), 0, static_cast<int>(w.bytes().size())),
               std::length_error);
  omniform_msgs::team_pose_t out;
  EXPECT_EQ(DecodeStatus::kBadLength, GuardedDecode(w.bytes().data(), w.bytes().size(), &out));
}

TEST_F(GuardedDecodeTest, RejectsBooleanOtherThanZeroOrOne) {
  std::vector<uint8_t> bytes = Encode(Sample<omniform_msgs::command_t>());
  ASSERT_EQ(1, bytes.back());  // `saturated` is the last field
  bytes.back() = 2;
  omniform_msgs::command_t out;
  EXPECT_EQ(DecodeStatus::kBadValue, GuardedDecode(bytes.data(), bytes.size(), &out));
}

TEST_F(GuardedDecodeTest, RejectsStringWithoutTerminatingNul) {
  WireWriter w;
  w.I64(omniform_msgs::heartbeat_t::getHash()).I64(1).I32(2).I64(3).I32(2).Raw({'a', 'b'}).I8(1);
  omniform_msgs::heartbeat_t out;
  EXPECT_EQ(DecodeStatus::kBadValue, GuardedDecode(w.bytes().data(), w.bytes().size(), &out));
}

TEST_F(GuardedDecodeTest, RejectsStringWithEmbeddedNul) {
  // lcm-gen would keep "a\0b" but encode it back as "a": not one message.
  WireWriter w;
  w.I64(omniform_msgs::heartbeat_t::getHash()).I64(1).I32(2).I64(3).I32(4).Raw({'a', 0, 'b', 0}).I8(1);
  omniform_msgs::heartbeat_t out;
  EXPECT_EQ(DecodeStatus::kBadValue, GuardedDecode(w.bytes().data(), w.bytes().size(), &out));
}

TEST_F(GuardedDecodeTest, RejectsTrailingBytes) {
  std::vector<uint8_t> bytes = Encode(Sample<omniform_msgs::pose_truth_t>());
  bytes.push_back(0);
  omniform_msgs::pose_truth_t out;
  EXPECT_EQ(DecodeStatus::kTrailingBytes, GuardedDecode(bytes.data(), bytes.size(), &out));
}

TEST_F(GuardedDecodeTest, UnknownTypeIsAStatusNotACrash) {
  LcmSchemaRegistry empty;
  const std::vector<uint8_t> bytes = Encode(Sample<omniform_msgs::command_t>());
  omniform_msgs::command_t out;
  EXPECT_EQ(DecodeStatus::kUnknownType, GuardedDecode(bytes.data(), bytes.size(), &out, empty));
}

TEST(DecodeCounters, CountsPerChannelAndStatus) {
  DecodeCounters counters;
  counters.Record("R1.CMD", DecodeStatus::kOk);
  counters.Record("R1.CMD", DecodeStatus::kTruncated);
  counters.Record("R1.CMD", DecodeStatus::kBadLength);
  counters.Record("R2.CMD", DecodeStatus::kOk);
  EXPECT_EQ(1u, counters.Get("R1.CMD").accepted);
  EXPECT_EQ(2u, counters.Get("R1.CMD").rejected());
  EXPECT_EQ(1u, counters.Get("R1.CMD").by_status[static_cast<size_t>(DecodeStatus::kTruncated)]);
  EXPECT_EQ(0u, counters.Get("R2.CMD").rejected());
  EXPECT_EQ(0u, counters.Get("R3.CMD").accepted);
  EXPECT_EQ(2u, counters.TotalRejected());
}

}  // namespace
}  // namespace omniform::messages
