#pragma once
// The one exception type of bad configuration (tier 1 of STYLE.md's errors).

#include <stdexcept>
#include <string>

namespace omniform::config {

/// Exit code every tool returns when it stops on a ConfigError (DESIGN.md,
/// "Contract of the tools": 2 = bad arguments or bad config).
inline constexpr int kConfigErrorExitCode = 2;

/// A configuration file that cannot be used: missing, unreadable, malformed
/// YAML, a missing / unknown / wrongly typed / out-of-range key, or values
/// that contradict each other. what() is one line:
///
///     configs/x.yaml: gains.k1: expected a number > 0, got -1
///
/// i.e. `<file>: <key path>: <what was expected and what was found>`, the key
/// path segment being left out when the error concerns the whole file. A
/// tool prints what() on stderr and exits with ExitCodeFor(error).
class ConfigError : public std::runtime_error {
 public:
  /// @param file      name of the configuration (a path, or the name given to
  ///                  LoadScenarioConfigFromString).
  /// @param key_path  dotted path of the offending key, e.g.
  ///                  `robots[2].camera.xi`; empty for file-level errors.
  /// @param detail    what was expected and what was found.
  ConfigError(std::string file, std::string key_path, std::string detail);

  const std::string& file() const { return file_; }
  const std::string& key_path() const { return key_path_; }
  const std::string& detail() const { return detail_; }

 private:
  std::string file_;
  std::string key_path_;
  std::string detail_;
};

/// The process exit code for a configuration error: kConfigErrorExitCode.
int ExitCodeFor(const ConfigError& error);

}  // namespace omniform::config
