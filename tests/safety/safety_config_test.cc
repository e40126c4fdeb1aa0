// The `safety` section of a scenario (config/safety_config.h): defaults off,
// keys read, and bad values refused with the file, the key and what was expected.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "omniform/config/scenario_config.h"

namespace omniform::config {
namespace {

std::string PaperText() {
  std::ifstream file(std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml");
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

std::string ErrorOf(const std::string& section) {
  try {
    LoadScenarioConfigFromString(PaperText() + section, "safety_case.yaml");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(SafetyConfig, OffByDefault) {
  const ScenarioConfig scenario = LoadScenarioConfigFromString(PaperText(), "paper.yaml");
  EXPECT_FALSE(scenario.safety.enabled);
}

TEST(SafetyConfig, ReadsItsKeys) {
  const ScenarioConfig scenario = LoadScenarioConfigFromString(
      PaperText() + "\nsafety:\n  enabled: true\n  min_distance_m: 0.7\n  gamma: 1.5\n", "safety.yaml");
  EXPECT_TRUE(scenario.safety.enabled);
  EXPECT_DOUBLE_EQ(scenario.safety.min_distance, 0.7);
  EXPECT_DOUBLE_EQ(scenario.safety.obstacle_min_distance, 0.7);  // absent: min_distance_m
  EXPECT_DOUBLE_EQ(scenario.safety.gamma, 1.5);
  const ScenarioConfig obstacle = LoadScenarioConfigFromString(
      PaperText() + "\nsafety:\n  enabled: true\n  obstacle_min_distance_m: 0.35\n", "safety.yaml");
  EXPECT_DOUBLE_EQ(obstacle.safety.min_distance, 0.6);
  EXPECT_DOUBLE_EQ(obstacle.safety.obstacle_min_distance, 0.35);
}

TEST(SafetyConfig, RefusesBadValuesByKey) {
  for (const char* bad : {"min_distance_m: 0", "min_distance_m: -0.5", "gamma: 0", "gamma: -1", "gamma: .nan",
                          "obstacle_min_distance_m: 0"}) {
    const std::string message = ErrorOf(std::string("\nsafety:\n  enabled: true\n  ") + bad + "\n");
    const std::string key = std::string(bad).substr(0, std::string(bad).find(':'));
    EXPECT_NE(message.find("safety_case.yaml"), std::string::npos) << message;
    EXPECT_NE(message.find("safety." + key), std::string::npos) << message;
    EXPECT_NE(message.find("> 0"), std::string::npos) << message;
  }
  const std::string unknown = ErrorOf("\nsafety:\n  enabled: true\n  min_distance: 0.5\n");
  EXPECT_NE(unknown.find("safety.min_distance"), std::string::npos) << unknown;
}

}  // namespace
}  // namespace omniform::config
