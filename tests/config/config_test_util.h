// Helpers shared by the config tests.
#pragma once

#include <functional>
#include <string>

#include "omniform/config/config_error.h"

namespace omniform::config::testing {

inline constexpr double kPi = 3.14159265358979323846;

/// what() of the ConfigError that `action` throws, or a marker that fails every match.
inline std::string ErrorOf(const std::function<void()>& action) {
  try {
    action();
  } catch (const ConfigError& error) {
    return error.what();
  }
  return "<no ConfigError thrown>";
}

}  // namespace omniform::config::testing
