#include "cli/robot_scenario.h"

#include <cstdio>

namespace omniform::cli {

std::optional<config::ScenarioConfig> LoadRobotScenario(const std::string& tool, const std::string& config_path,
                                                        int robot) {
  config::ScenarioConfig scenario;
  try {
    scenario = config::LoadScenarioConfig(config_path);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return std::nullopt;
  }
  if (robot < 1 || robot > static_cast<int>(scenario.robots.size())) {
    std::fprintf(stderr, "%s: --robot %d: %s has robots 1..%zu\n", tool.c_str(), robot, config_path.c_str(),
                 scenario.robots.size());
    return std::nullopt;
  }
  return scenario;
}

}  // namespace omniform::cli
