// What formation_bench --json records beside its figures, so that figures
// from different runs can be told apart (DESIGN.md "Contract of the tools"):
// the commit the binary was built from and the machine it ran on.
#pragma once

#include <istream>
#include <string>

namespace omniform::bench {

struct RunEnvironment {
  /// `git describe --always --dirty` of the source tree when formation_bench
  /// was built ([TAG-N-g]HASH[-dirty]); "unknown" when it was not built from
  /// a git checkout or git was not there.
  std::string commit;
  /// std::thread::hardware_concurrency(); 0 when the system does not say.
  unsigned cores = 0;
  /// The first "model name" of /proc/cpuinfo; "unknown" without one.
  std::string cpu_model;
};

RunEnvironment CurrentRunEnvironment();

/// The value of the first "model name" line of a /proc/cpuinfo text,
/// trimmed; "unknown" when there is none or it is empty.
std::string CpuModelFromCpuinfo(std::istream& cpuinfo);

}  // namespace omniform::bench
