// formation_bench's registry: every benchmark measures ours and its peer in
// the same run, on the same inputs, and reports both (DESIGN.md contract).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace omniform::bench {

struct Result {
  std::string name;
  double ours_us = 0;  // our figure, microseconds (per message, per frame, ...)
  double peer_us = 0;  // the peer's figure, same unit
  std::string peer;    // what the peer is
  std::string note;    // what the figure means, e.g. "per message" or "p99"
  double ratio() const { return ours_us > 0 ? peer_us / ours_us : 0; }  // > 1: we are faster
};

struct Benchmark {
  std::string name;  // group name, for --only
  std::function<std::vector<Result>()> run;
};

std::vector<Benchmark>& Registry();

struct Registrar {
  Registrar(const std::string& name, std::function<std::vector<Result>()> run) {
    Registry().push_back({name, std::move(run)});
  }
};

}  // namespace omniform::bench
