// Seeded random-mutation fuzzing of the guarded decode path: for every message
// type, >= 100 000 mutated buffers. Run under AddressSanitizer + UBSan, any
// out-of-bounds read, bad bool load or uncaught exception fails the test.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "messages/sample_messages.h"
#include "omniform/messages/guarded_decode.h"

namespace omniform::messages {
namespace {

using omniform::testing::Encode;
using omniform::testing::Sample;

constexpr int kMutationsPerType = 100000;

// Values that lengths and counts are most likely to be broken with.
constexpr int32_t kNastyInts[] = {0, -1, 1, 2, INT32_MIN, INT32_MAX, (1 << 29) + 1, 1 << 28, 255,
                                  256, 32767, -32768, 65535};

std::vector<uint8_t> Mutate(const std::vector<uint8_t>& original, std::mt19937_64& rng) {
  std::vector<uint8_t> bytes = original;
  const int mutations = 1 + static_cast<int>(rng() % 4);
  for (int m = 0; m < mutations; ++m) {
    const size_t at = bytes.empty() ? 0 : rng() % bytes.size();
    switch (rng() % 7) {
      case 0:  // flip a bit
        if (!bytes.empty()) bytes[at] ^= static_cast<uint8_t>(1u << (rng() % 8));
        break;
      case 1:  // a random byte
        if (!bytes.empty()) bytes[at] = static_cast<uint8_t>(rng());
        break;
      case 2: {  // a nasty 32-bit value, big-endian, where a length may be
        const int32_t v = kNastyInts[rng() % std::size(kNastyInts)];
        for (int b = 0; b < 4 && at + static_cast<size_t>(b) < bytes.size(); ++b) {
          bytes[at + static_cast<size_t>(b)] = static_cast<uint8_t>(static_cast<uint32_t>(v) >> (24 - 8 * b));
        }
        break;
      }
      case 3: {  // a nasty 16-bit value
        const uint16_t v = static_cast<uint16_t>(kNastyInts[rng() % std::size(kNastyInts)]);
        if (at + 1 < bytes.size()) {
          bytes[at] = static_cast<uint8_t>(v >> 8);
          bytes[at + 1] = static_cast<uint8_t>(v);
        }
        break;
      }
      case 4:  // truncate
        bytes.resize(bytes.empty() ? 0 : rng() % bytes.size());
        break;
      case 5:  // append garbage
        for (int n = static_cast<int>(rng() % 8); n > 0; --n) bytes.push_back(static_cast<uint8_t>(rng()));
        break;
      case 6: {  // duplicate a slice
        if (bytes.size() > 2) {
          const size_t from = rng() % bytes.size();
          const size_t length = std::min<size_t>(rng() % 16, bytes.size() - from);
          const std::vector<uint8_t> slice(bytes.begin() + static_cast<long>(from),
                                           bytes.begin() + static_cast<long>(from + length));
          bytes.insert(bytes.begin() + static_cast<long>(at), slice.begin(), slice.end());
        }
        break;
      }
    }
  }
  return bytes;
}

template <typename T>
class DecodeFuzz : public ::testing::Test {
 protected:
  void SetUp() override { omniform::testing::RegisterProbeSchema(); }
};

using MessageTypes =
    ::testing::Types<omniform_msgs::frame_t, omniform_msgs::detection_t, omniform_msgs::detections_t,
                     omniform_msgs::obstacle_t, omniform_msgs::leader_estimate_t,
                     omniform_msgs::robot_pose_t, omniform_msgs::team_pose_t,
                     omniform_msgs::formation_edge_t, omniform_msgs::formation_t,
                     omniform_msgs::command_t, omniform_msgs::mode_t, omniform_msgs::pose_truth_t,
                     omniform_msgs::sim_clock_t, omniform_msgs::heartbeat_t,
                     omniform_msgs::object_truth_t, omniform_msgs::run_info_t,
                     omniform_test::probe_outer_t>;
TYPED_TEST_SUITE(DecodeFuzz, MessageTypes);

TYPED_TEST(DecodeFuzz, MutatedBuffersAreRejectedOrDecodeCanonically) {
  const std::vector<uint8_t> original = Encode(Sample<TypeParam>());
  {
    TypeParam out;
    ASSERT_EQ(DecodeStatus::kOk, GuardedDecode(original.data(), original.size(), &out));
  }
  std::mt19937_64 rng(0x0f0f0f0fULL ^ std::hash<std::string>{}(TypeParam::getTypeName()));
  int accepted_changed = 0;
  int rejected = 0;
  for (int i = 0; i < kMutationsPerType; ++i) {
    const std::vector<uint8_t> bytes = Mutate(original, rng);
    TypeParam out;
    const DecodeStatus status = GuardedDecode(bytes.data(), bytes.size(), &out);
    if (status == DecodeStatus::kOk) {
      // What is accepted is exactly one message: encoding it again gives the same bytes.
      ASSERT_EQ(bytes, Encode(out)) << "mutation " << i;
      accepted_changed += bytes != original;
    } else {
      ASSERT_NE(DecodeStatus::kDecodeFailed, status) << "walk accepted what lcm-gen refused, mutation " << i;
      ++rejected;
    }
  }
  // The fuzzer reached both sides of the decision.
  EXPECT_GT(rejected, kMutationsPerType / 10);
  EXPECT_GT(accepted_changed, 0);
}

}  // namespace
}  // namespace omniform::messages
