#include "bench/benchmark.h"

namespace omniform::bench {

std::vector<Benchmark>& Registry() {
  static std::vector<Benchmark> registry;
  return registry;
}

}  // namespace omniform::bench
