// Process-level run control: SIGINT/SIGTERM and fatal agent errors both end
// up in WaitForExit(), so that a main can stop its agents in order, flush its
// logs and return the right exit code (DESIGN.md "Contract of the tools").
#pragma once

#include <optional>
#include <string>

namespace omniform::agents {

/// Blocks SIGINT and SIGTERM in the calling thread and every thread it
/// starts afterwards: call first in main(), before any thread exists, so that
/// the signals are taken only by WaitForExit().
void BlockTerminationSignals();

/// Asks the process to stop with `exit_code` (thread-safe, from any thread).
/// The first request wins; `reason` is kept for the caller.
void RequestExit(int exit_code, const std::string& reason);

struct ExitRequest {
  int exit_code = 0;
  std::string reason;  // "SIGINT", "SIGTERM", "timeout" or the RequestExit reason
};

/// Waits for SIGINT/SIGTERM (exit code 0), a RequestExit(), or, when
/// `timeout_s` >= 0, that many seconds (reason "timeout", exit code 0).
ExitRequest WaitForExit(double timeout_s = -1.0);

/// As WaitForExit, but a timeout is not an exit: nothing after `seconds`
/// (for a main that prints progress between waits).
std::optional<ExitRequest> WaitForExitFor(double seconds);

/// True once an exit was requested or a signal taken.
bool ExitRequested();

}  // namespace omniform::agents
