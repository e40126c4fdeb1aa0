#include "omniform/config/bridge_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "omniform/config/scenario_config.h"

namespace omniform::config {
namespace {

using ::testing::HasSubstr;

std::string Scenario(const std::string& bridge_section) {
  std::ifstream file(std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_leader_following.yaml");
  std::stringstream text;
  text << file.rdbuf();
  return text.str() + "\n" + bridge_section;
}

std::string ErrorOf(const std::string& bridge_section) {
  try {
    LoadScenarioConfigFromString(Scenario(bridge_section), "cb.yaml");
  } catch (const ConfigError& error) {
    return error.what();
  }
  return "<no ConfigError thrown>";
}

TEST(BridgeConfig, AbsentSectionGivesTheDefaults) {
  const ScenarioConfig scenario = LoadScenarioConfigFromString(Scenario(""), "cb.yaml");
  EXPECT_DOUBLE_EQ(scenario.bridge.watchdog_timeout, 0.25);
  EXPECT_EQ(scenario.bridge.serial.device, "/dev/ttyUSB0");
  EXPECT_EQ(scenario.bridge.serial.baud, 115200);
  EXPECT_EQ(scenario.bridge.video.size_mismatch, FrameSizePolicy::kRefuse);
  EXPECT_EQ(scenario.bridge.drive.throttle_dead_band, 10);
}

TEST(BridgeConfig, EveryKeyIsRead) {
  const ScenarioConfig scenario = LoadScenarioConfigFromString(
      Scenario("bridge:\n"
               "  watchdog_s: 0.3\n"
               "  serial: {device: /dev/serial/by-id/cb2, baud: 57600, reconnect_period_s: 0.5, resend_period_s: 0.05}\n"
               "  video: {source: \"1\", frame_rate_hz: 15, size_mismatch: resize, loop: true, jpeg_quality: 80}\n"
               "  drive: {throttle_per_mps: 80, throttle_dead_band: 12, min_speed_mps: 0.05, max_forward_throttle: 110,\n"
               "          max_reverse_throttle: 60, full_scale_steering_deg: 25, max_steering_command: 120,\n"
               "          steering_trim: -4, invert_steering: true}\n"),
      "cb.yaml");
  const BridgeConfig& b = scenario.bridge;
  EXPECT_DOUBLE_EQ(b.watchdog_timeout, 0.3);
  EXPECT_EQ(b.serial.device, "/dev/serial/by-id/cb2");
  EXPECT_EQ(b.serial.baud, 57600);
  EXPECT_DOUBLE_EQ(b.serial.reconnect_period, 0.5);
  EXPECT_DOUBLE_EQ(b.serial.resend_period, 0.05);
  EXPECT_EQ(b.video.source, "1");
  EXPECT_DOUBLE_EQ(b.video.frame_rate, 15);
  EXPECT_EQ(b.video.size_mismatch, FrameSizePolicy::kResize);
  EXPECT_TRUE(b.video.loop);
  EXPECT_EQ(b.video.jpeg_quality, 80);
  EXPECT_DOUBLE_EQ(b.drive.throttle_per_mps, 80);
  EXPECT_EQ(b.drive.throttle_dead_band, 12);
  EXPECT_DOUBLE_EQ(b.drive.min_speed, 0.05);
  EXPECT_EQ(b.drive.max_forward_throttle, 110);
  EXPECT_EQ(b.drive.max_reverse_throttle, 60);
  EXPECT_NEAR(b.drive.full_scale_steering_angle, 25 * 3.14159265358979 / 180, 1e-12);
  EXPECT_EQ(b.drive.max_steering_command, 120);
  EXPECT_EQ(b.drive.steering_trim, -4);
  EXPECT_TRUE(b.drive.invert_steering);
}

TEST(BridgeConfig, CommittedClodbusterConfigLoads) {
  const ScenarioConfig scenario = LoadScenarioConfig(std::string(OMNIFORM_SOURCE_DIR) + "/configs/clodbuster_bridge.yaml");
  EXPECT_EQ(scenario.robots.size(), 2u);
  EXPECT_DOUBLE_EQ(scenario.bridge.watchdog_timeout, 0.25);
}

TEST(BridgeConfig, UnknownKeyIsNamed) {
  EXPECT_THAT(ErrorOf("bridge:\n  serial: {device: /dev/ttyS0, bud: 9600}\n"), HasSubstr("bridge.serial.bud"));
  EXPECT_THAT(ErrorOf("bridge:\n  watchdog: 0.25\n"), HasSubstr("bridge.watchdog"));
}

TEST(BridgeConfig, NonStandardBaudIsRefused) {
  const std::string error = ErrorOf("bridge:\n  serial: {baud: 12345}\n");
  EXPECT_THAT(error, HasSubstr("cb.yaml: bridge.serial.baud"));
  EXPECT_THAT(error, HasSubstr("expected a standard baud rate"));
  EXPECT_THAT(error, HasSubstr("got 12345"));
  EXPECT_THAT(ErrorOf("bridge:\n  serial: {baud: -9600}\n"), HasSubstr("bridge.serial.baud"));
}

TEST(BridgeConfig, OutOfRangeValuesAreRefused) {
  EXPECT_THAT(ErrorOf("bridge:\n  watchdog_s: 0\n"), HasSubstr("bridge.watchdog_s: expected a number in (0, 5]"));
  EXPECT_THAT(ErrorOf("bridge:\n  drive: {max_forward_throttle: 200}\n"), HasSubstr("bridge.drive.max_forward_throttle"));
  EXPECT_THAT(ErrorOf("bridge:\n  drive: {throttle_dead_band: 50, max_forward_throttle: 40}\n"),
              HasSubstr("bridge.drive.throttle_dead_band: expected less than max_forward_throttle (40), got 50"));
  EXPECT_THAT(ErrorOf("bridge:\n  video: {size_mismatch: stretch}\n"), HasSubstr("bridge.video.size_mismatch"));
  EXPECT_THAT(ErrorOf("bridge:\n  video: {source: 0}\n"), HasSubstr("bridge.video.source"));
}

// The quality of the frames the bridge sends JPEG-encoded over udpm://:
// libjpeg's 1..100, an integer; anything else is named with what is expected.
TEST(BridgeConfig, JpegQualityOutsideOneToHundredIsRefused) {
  for (const char* value : {"0", "101", "-5", "90.5", "high"}) {
    const std::string error = ErrorOf(std::string("bridge:\n  video: {jpeg_quality: ") + value + "}\n");
    EXPECT_THAT(error, HasSubstr("cb.yaml: bridge.video.jpeg_quality: expected an integer in [1, 100]")) << value;
    EXPECT_THAT(error, HasSubstr("got")) << value;
  }
  for (const int value : {1, 100}) {
    const ScenarioConfig scenario = LoadScenarioConfigFromString(
        Scenario("bridge:\n  video: {jpeg_quality: " + std::to_string(value) + "}\n"), "cb.yaml");
    EXPECT_EQ(scenario.bridge.video.jpeg_quality, value);
  }
}

}  // namespace
}  // namespace omniform::config
