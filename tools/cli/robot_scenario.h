// Loading the scenario of one robot's process (formation_node,
// formation_bridge): the config, checked, and a robot that is in it. On
// failure the message is on stderr, prefixed with the tool's name, and the
// caller exits with kExitBadInput.
#pragma once

#include <optional>
#include <string>

#include "omniform/config/scenario_config.h"

namespace omniform::cli {

std::optional<config::ScenarioConfig> LoadRobotScenario(const std::string& tool, const std::string& config_path,
                                                        int robot);

}  // namespace omniform::cli
