#include "omniform/config/config_error.h"

#include <utility>

namespace omniform::config {
namespace {

std::string OneLine(const std::string& file, const std::string& key_path,
                    const std::string& detail) {
  std::string line = file.empty() ? std::string("<config>") : file;
  if (!key_path.empty()) line += ": " + key_path;
  line += ": " + detail;
  // what() is documented as one line; a value echoed from the file must not break it.
  for (char& c : line) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return line;
}

}  // namespace

ConfigError::ConfigError(std::string file, std::string key_path, std::string detail)
    : std::runtime_error(OneLine(file, key_path, detail)),
      file_(std::move(file)),
      key_path_(std::move(key_path)),
      detail_(std::move(detail)) {}

int ExitCodeFor(const ConfigError& /*error*/) { return kConfigErrorExitCode; }

}  // namespace omniform::config
