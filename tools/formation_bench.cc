// formation_bench: omniform's benchmarks, each beside its peer measured in
// the same run on the same inputs (DESIGN.md "Contract of the tools").
//
//   formation_bench [--only NAME] [--json FILE]
//
// --json FILE: { "commit": str, "machine": { "cores": int, "cpu_model": str },
//   "benchmarks": [ { "name", "ours_us", "peer_us", "peer", "ratio", "unit" } ] }
// (bench/run_environment.h says where commit and machine come from).
//
// Exit codes: 0 done, 1 a benchmark failed, 2 bad arguments.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "bench/benchmark.h"
#include "bench/run_environment.h"
#include "cli/command_line.h"
#include "omniform/report/json_writer.h"

namespace {

const char* kKeys =
    "{only  |       | run only the benchmark group NAME}"
    "{json  |       | also write the results to FILE as JSON}"
    "{list  | false | list the benchmark groups and exit}";

}  // namespace

int main(int argc, char** argv) {
  omniform::cli::CommandLine command_line(
      argc, argv, kKeys, "formation_bench: omniform's benchmarks beside their peers, measured in one run");
  if (!command_line.Ok()) return command_line.ExitCode();
  const std::string only = command_line.Get<std::string>("only");
  const std::string json = command_line.Get<std::string>("json");
  auto& registry = omniform::bench::Registry();
  if (command_line.Get<bool>("list")) {
    for (const auto& b : registry) std::printf("%s\n", b.name.c_str());
    return 0;
  }
  bool found = only.empty();
  for (const auto& b : registry) found = found || b.name == only;
  if (!found) {
    std::fprintf(stderr, "formation_bench: --only %s: no such benchmark group (see --list)\n", only.c_str());
    return 2;
  }

  std::vector<omniform::bench::Result> results;
  for (const auto& benchmark : registry) {
    if (!only.empty() && benchmark.name != only) continue;
    try {
      for (auto& r : benchmark.run()) {
        std::printf("%-26s ours %10.2f us   peer %10.2f us   ratio %6.2f   (%s; peer: %s)\n",
                    r.name.c_str(), r.ours_us, r.peer_us, r.ratio(), r.note.c_str(), r.peer.c_str());
        std::fflush(stdout);
        results.push_back(std::move(r));
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "formation_bench: %s failed: %s\n", benchmark.name.c_str(), e.what());
      return 1;
    }
  }

  if (!json.empty()) {
    const omniform::bench::RunEnvironment environment = omniform::bench::CurrentRunEnvironment();
    omniform::report::JsonWriter out;
    out.BeginObject();
    out.Member("commit", environment.commit);
    out.Key("machine").BeginObject();
    out.Member("cores", environment.cores).Member("cpu_model", environment.cpu_model);
    out.EndObject();
    out.Key("benchmarks").BeginArray();
    for (const auto& r : results) {
      out.BeginObject()
          .Member("name", r.name)
          .Member("ours_us", r.ours_us)
          .Member("peer_us", r.peer_us)
          .Member("peer", r.peer)
          .Member("ratio", r.ratio())
          .Member("unit", r.note)
          .EndObject();
    }
    out.EndArray();
    out.EndObject();
    if (!omniform::report::WriteJsonFile(out, json)) {
      std::fprintf(stderr, "formation_bench: --json %s: cannot be written\n", json.c_str());
      return 2;
    }
  }
  return 0;
}
