#pragma once
// ReplaySummary: the verdict of one formation_replay run — what was replayed,
// where the new outputs differ from the logged ones, what was wrong with the
// log — as a table for the terminal and as JSON (`--json FILE`):
//
// { "log": str, "scenario": str, "config": str,       # where the scenario came from
//   "robots": [int], "ticks_replayed": int, "first_open_tick": int,   # -1: none
//   "frames_fed": int, "wall_s": num, "ticks_per_s": num,
//   "identical": bool, "comparable": bool, "log_complete": bool, "log_problems": [str],
//   "handler_errors": int, "formations_relayed": int,
//   "channels": [ { "robot": int, "channel": str, "compared": int, "differing": int,
//                   "first_tick": int, "first_detail": str } ],   # every channel compared
//   "unanswered": [ { "robot": int, "count": int, "first_tick": int } ] }
//
// comparable = false: the log's frames are lossy (LoggedRun::frames_lossy), so
// the replay's outputs cannot be the live run's bit for bit; the replay then
// passes when it ran through: every awaited answer came, no handler error,
// a complete log (DESIGN.md "Logs and replay").
#include <cstdint>
#include <string>
#include <vector>

#include "omniform/replay/logged_run.h"
#include "omniform/replay/output_comparison.h"
#include "omniform/replay/run_replayer.h"

namespace omniform::replay {

struct ReplaySummary {
  std::string log;
  std::string scenario;
  std::string config;               ///< "SIM.RUN_INFO" or the --config path
  std::vector<int> robots;
  std::vector<ChannelDiff> channels;
  std::vector<std::string> log_problems;
  bool log_complete = true;
  /// False for a log whose frames were logged lossy (see the top).
  bool comparable = true;
  /// What else the replay has to say, one line each (ticks not waited for,
  /// robots declared unresponsive).
  std::vector<std::string> notes;
  int64_t ticks_replayed = 0;
  int64_t first_open_tick = -1;
  int64_t frames_fed = 0;
  double wall_seconds = 0.0;
  uint64_t handler_errors = 0;
  int64_t formations_relayed = 0;
  struct Unanswered {
    int robot = 0;
    int64_t count = 0;
    int64_t first_tick = -1;
  };
  std::vector<Unanswered> unanswered;

  /// Every channel identical, every CMD answered, no handler error.
  bool Identical() const;
  /// Identical() on a complete log, or on a log not comparable every answer
  /// and no handler error: formation_replay's exit code 0.
  bool Passed() const {
    const bool ran_through = unanswered.empty() && handler_errors == 0;
    return (comparable ? Identical() : ran_through) && log_complete && first_open_tick < 0;
  }
};

/// Gathers the summary of a replay and its comparison.
ReplaySummary Summarize(const LoggedRun& log, const ReplayResult& result, const std::vector<ChannelDiff>& diffs,
                        const std::string& scenario, const std::string& config_source);

/// The table: one line per channel, then the verdict.
std::string FormatSummary(const ReplaySummary& summary, bool channels_table);

/// Writes the JSON above to `path` with report::JsonWriter (RFC 8259 JSON,
/// integers exact); false if it cannot be written.
bool WriteSummaryJson(const ReplaySummary& summary, const std::string& path);

}  // namespace omniform::replay
