#pragma once
// A run's LCM log (DESIGN.md "Processes and data flow": `file://` logs written
// by `--log`), read into typed messages for the report.
//
// ReadRunLog() walks the file's event framing itself before lcm::LogFile reads
// an event: LCM 1.3.1's reader asserts on a channel length ≥ 1000, and
// allocates and reads whatever a corrupt data length says, so a damaged log
// would abort the process. Each event whose header is sane (magic word,
// channel length 1..999 of printable characters, data that fits in the file)
// is then read with lcm::LogFile and decoded with
// messages::GuardedDecode(); after a damaged stretch the walk resynchronises
// on the next magic word. What could not be read is described in `problems`
// and counted, never thrown: a truncated or corrupt log still gives a report.
//
// Only the channels the report uses are kept (see RunLog's fields); frames are
// counted, their pixels dropped. Every vector is in log order; times are the
// messages' own `utime` (µs of the run's clock), not the log's wall stamps.
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "omniform/messages/messages.h"

namespace omniform::report {

/// Bad input to the report: a missing or unreadable file, a file that holds
/// no LCM event at all. The message names the file and what was wrong.
class ReportInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One R<i>.IMAGE frame, without its pixels.
struct FrameRecord {
  int64_t utime = 0;
  int robot = 0;
};

/// One R<i>.DETECTIONS message, reduced to what the metrics count.
struct DetectionsRecord {
  int64_t utime = 0;
  int robot = 0;
  bool frame_rejected = false;
};

struct RunLog {
  std::string path;
  std::vector<omniform_msgs::pose_truth_t> truths;            ///< R<i>.POSE_TRUTH
  std::vector<omniform_msgs::command_t> commands;             ///< R<i>.CMD
  std::vector<omniform_msgs::mode_t> modes;                   ///< R<i>.MODE
  std::vector<omniform_msgs::leader_estimate_t> estimates;    ///< R<i>.LEADER_ESTIMATE
  std::vector<omniform_msgs::formation_t> formations;         ///< TEAM.FORMATION
  std::vector<omniform_msgs::team_pose_t> team_poses;         ///< TEAM.POSE
  std::vector<omniform_msgs::sim_clock_t> clocks;             ///< SIM.CLOCK
  std::vector<FrameRecord> frames;                            ///< R<i>.IMAGE
  std::vector<DetectionsRecord> detections;                   ///< R<i>.DETECTIONS

  int64_t events_read = 0;     ///< events framed correctly and read
  int64_t events_ignored = 0;  ///< on channels the report does not use
  /// Events whose payload GuardedDecode refused (or whose `robot` field
  /// disagrees with the channel's R<i>), per channel.
  std::map<std::string, int64_t> rejected_by_channel;
  /// Damage to the file's framing, e.g. "truncated at byte 1234 (event 17): the
  /// data ends 200 bytes early"; empty for a whole log.
  std::vector<std::string> problems;
  int64_t bytes_skipped = 0;   ///< bytes in damaged stretches

  int64_t RejectedCount() const;
  /// No framing damage and no rejected message.
  bool Complete() const { return problems.empty() && RejectedCount() == 0; }
};

/// Reads the log at `path`. Throws ReportInputError naming `path` when the
/// file cannot be opened or holds no well-framed LCM event; any other damage
/// is reported in RunLog::problems / rejected_by_channel.
RunLog ReadRunLog(const std::string& path);

}  // namespace omniform::report
