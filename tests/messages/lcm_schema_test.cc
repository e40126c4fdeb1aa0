#include "omniform/messages/lcm_schema.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace omniform::messages {
namespace {

using ::testing::HasSubstr;

std::string ParseError(const std::string& text) {
  LcmSchemaRegistry registry;
  try {
    registry.AddSchemaText(text, "bad.lcm");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(LcmSchemaRegistry, KnowsEveryOmniformMessage) {
  const LcmSchemaRegistry& registry = LcmSchemaRegistry::Global();
  for (const char* name : {"frame_t", "detection_t", "detections_t", "obstacle_t", "leader_estimate_t",
                           "robot_pose_t", "team_pose_t", "formation_edge_t", "formation_t",
                           "command_t", "mode_t", "pose_truth_t", "sim_clock_t", "heartbeat_t"}) {
    EXPECT_TRUE(registry.Contains(name)) << name;
    EXPECT_TRUE(registry.Contains(std::string("omniform_msgs.") + name)) << name;
  }
  EXPECT_FALSE(registry.Contains("no_such_t"));
}

TEST(LcmSchemaRegistry, ReportsSyntaxErrorsWithSourceAndLine) {
  EXPECT_THAT(ParseError("package p;\nstruct a {\n  int32_t x\n}"), HasSubstr("bad.lcm:4: expected ';'"));
  EXPECT_THAT(ParseError("package p; struct a { double v[n]; }"),
              HasSubstr("dimension 'n' of 'v' is not an earlier integer field"));
  EXPECT_THAT(ParseError("package p; struct a { double n; double v[n]; }"),
              HasSubstr("not an earlier integer field"));
  EXPECT_THAT(ParseError("/* open"), HasSubstr("unterminated comment"));
  EXPECT_THAT(ParseError("union x {}"), HasSubstr("expected 'package' or 'struct'"));
  EXPECT_THAT(ParseError("package p; struct a { int32_t x;"), HasSubstr("unexpected end"));
}

TEST(LcmSchemaRegistry, SkipsConstantsAndComments) {
  LcmSchemaRegistry registry;
  registry.AddSchemaText(
      "package p; /* block */ struct a { const int8_t K = 1, L = 2; // line\n int8_t x; }", "a.lcm");
  EXPECT_TRUE(registry.Contains("p.a"));
  // Hash, then the single int8: exactly nine bytes.
  const uint8_t bytes[10] = {0, 0, 0, 0, 0, 0, 0, 5, 1, 0};
  EXPECT_EQ(DecodeStatus::kOk, registry.Validate("a", 5, bytes, 9));
  EXPECT_EQ(DecodeStatus::kTrailingBytes, registry.Validate("a", 5, bytes, 10));
  EXPECT_EQ(DecodeStatus::kWrongFingerprint, registry.Validate("a", 6, bytes, 9));
  EXPECT_EQ(DecodeStatus::kTruncated, registry.Validate("a", 5, bytes, 8));
}

TEST(LcmSchemaRegistry, UnresolvedNestedTypeIsUnknown) {
  LcmSchemaRegistry registry;
  registry.AddSchemaText("package p; struct outer { inner i; }", "o.lcm");
  const uint8_t bytes[9] = {0, 0, 0, 0, 0, 0, 0, 1, 0};
  EXPECT_EQ(DecodeStatus::kUnknownType, registry.Validate("outer", 1, bytes, 9));
  registry.AddSchemaText("package p; struct inner { int8_t x; }", "i.lcm");
  EXPECT_EQ(DecodeStatus::kOk, registry.Validate("outer", 1, bytes, 9));
}

}  // namespace
}  // namespace omniform::messages
