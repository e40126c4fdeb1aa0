#include "cli/thread_selection.h"

#include <cstdio>
#include <cstdlib>

namespace omniform::cli {

bool ApplyThreadOptions(const std::string& tool, const CommandLine& command_line, config::RunParams* run) {
  if (command_line.Has("threads")) {
    const std::string mode = command_line.Get<std::string>("threads");
    bool known = false;
    for (const auto& [name, value] : config::ThreadModeNames()) {
      if (name == mode) {
        run->threads = value;
        known = true;
      }
    }
    if (!known) {
      std::fprintf(stderr, "%s: --threads %s: expected per_agent or pool\n", tool.c_str(), mode.c_str());
      return false;
    }
  }
  if (command_line.Has("pool-threads")) {
    const std::string text = command_line.Get<std::string>("pool-threads");
    char* end = nullptr;
    const long count = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || end == text.c_str() || *end != '\0' || count < 1 || count > 1024) {
      std::fprintf(stderr, "%s: --pool-threads %s: expected an integer in 1..1024\n", tool.c_str(), text.c_str());
      return false;
    }
    run->pool_threads = static_cast<int>(count);
  }
  return true;
}

}  // namespace omniform::cli
