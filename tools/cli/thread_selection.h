// --threads per_agent|pool and --pool-threads N: the command line's say over
// the config's run.threads and run.pool_threads (DESIGN.md "Live objects"),
// for every tool that runs robot nodes (formation_sim --inproc, formation_node).
#pragma once

#include <string>

#include "cli/command_line.h"
#include "omniform/config/scenario_config.h"

namespace omniform::cli {

/// The option lines to append to a tool's cv::CommandLineParser keys.
inline constexpr const char* kThreadKeys =
    "{threads   |        | how the robots' agents get threads: per_agent (one each) or pool (run.pool_threads workers shared); default: the config's run.threads}"
    "{pool-threads |     | with pool: the number of workers, 1..1024 (default: the config's run.pool_threads, else one per core)}";

/// Applies --threads and --pool-threads to `run`. On a bad value prints
/// `TOOL: --threads X: expected per_agent or pool` (or the --pool-threads
/// equivalent) and returns false: the caller exits with kExitBadInput.
bool ApplyThreadOptions(const std::string& tool, const CommandLine& command_line, config::RunParams* run);

}  // namespace omniform::cli
