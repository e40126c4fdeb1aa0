#pragma once
// The event walk under every reading of a run's LCM log (DESIGN.md "Processes
// and data flow": `file://` logs written by `--log`): the metrics pass of
// ReadRunLog() and the frames pass of the video (run_video.h) both go through
// WalkLogEvents(), so both see the same events in the same order.
//
// The walk checks each event's framing itself before lcm::LogFile reads it:
// LCM 1.3.1's reader asserts on a channel length ≥ 1000, and allocates and
// reads whatever a corrupt data length says, so a damaged log would abort the
// process. An event is read when its header is sane (magic word 0xEDA1DA01,
// channel length 1..999 of printable characters, data that fits in the
// file); after a damaged stretch the walk resynchronises on the next magic
// word; a truncated tail ends it. Damage is described and counted, never
// thrown. Memory: one event's data at a time.
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "omniform/messages/messages.h"

namespace lcm {
struct LogEvent;
}

namespace omniform::report {

/// Bad input to the report: a missing or unreadable file, a file that holds
/// no LCM event at all. The message names the file and what was wrong.
class ReportInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a walk read and what it could not.
struct LogWalkSummary {
  int64_t events_read = 0;  ///< events framed correctly and handed to the callback
  /// Damage to the framing, e.g. "truncated at byte 1234 (after 17 events): the
  /// event needs 200 bytes, 12 remain"; at most 20 listed, then a "... and N
  /// more" line. Empty for a whole log.
  std::vector<std::string> problems;
  int64_t bytes_skipped = 0;  ///< bytes in damaged stretches
};

/// Calls `on_event` for every well-framed event of the log at `path`, in file
/// order; the event (and its data) is valid during the call only. Throws
/// ReportInputError naming `path` when it is not a regular file or cannot be
/// opened; an empty or damaged file is not an error here (see the summary).
LogWalkSummary WalkLogEvents(const std::string& path, const std::function<void(const lcm::LogEvent&)>& on_event);

using messages::ParseRobotChannel;  ///< "R12.CMD" → robot 12, suffix "CMD" (messages.h)

}  // namespace omniform::report
