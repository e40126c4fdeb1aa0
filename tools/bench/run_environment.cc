#include "bench/run_environment.h"

#include <fstream>
#include <thread>

// Generated at build time by bench/git_revision.cmake: OMNIFORM_GIT_DESCRIBE.
#include "bench/git_revision.h"

namespace omniform::bench {

std::string CpuModelFromCpuinfo(std::istream& cpuinfo) {
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) != 0) continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const size_t start = line.find_first_not_of(" \t", colon + 1);
    const size_t end = line.find_last_not_of(" \t\r");
    if (start == std::string::npos || end < start) return "unknown";
    return line.substr(start, end - start + 1);
  }
  return "unknown";
}

RunEnvironment CurrentRunEnvironment() {
  RunEnvironment environment;
  environment.commit = OMNIFORM_GIT_DESCRIBE;
  environment.cores = std::thread::hardware_concurrency();
  std::ifstream cpuinfo("/proc/cpuinfo");
  environment.cpu_model = CpuModelFromCpuinfo(cpuinfo);
  return environment;
}

}  // namespace omniform::bench
