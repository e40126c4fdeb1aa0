#pragma once
// A run's LCM log (DESIGN.md "Processes and data flow": `file://` logs written
// by `--log`), read into typed messages for the report's metrics.
//
// ReadRunLog() walks the file with WalkLogEvents() (log_event_walker.h: the
// framing is checked before LCM reads an event, so a damaged log never aborts)
// and decodes each event with messages::GuardedDecode(). What could not be
// read is described in `problems` and counted, never thrown: a truncated or
// corrupt log still gives a report.
//
// Only the channels the report uses are kept (see RunLog's fields) and the
// pass stays lean: frames are counted, their pixels dropped (the video reads
// them in a pass of its own, run_video.h). Every vector is in log order;
// times are the messages' own `utime` (µs of the run's clock), not the log's
// wall stamps.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "omniform/messages/messages.h"
#include "omniform/report/log_event_walker.h"

namespace omniform::report {

/// One R<i>.IMAGE frame, without its pixels.
struct FrameRecord {
  int64_t utime = 0;
  int robot = 0;
};

/// One R<i>.DETECTIONS message, reduced to what the metrics count.
struct DetectionsRecord {
  int64_t utime = 0;
  int robot = 0;
  int64_t tick = 0;  ///< the frame's tick (matches the POSE_TRUTH of that tick)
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
  std::vector<omniform_msgs::object_truth_t> object_truths;   ///< SIM.OBJECT_TRUTH
  /// SIM.RUN_INFO: the first one (formation_sim publishes one per run).
  std::optional<omniform_msgs::run_info_t> run_info;
  std::vector<FrameRecord> frames;                            ///< R<i>.IMAGE
  std::vector<DetectionsRecord> detections;                   ///< R<i>.DETECTIONS

  int64_t events_read = 0;     ///< events framed correctly and read
  int64_t events_ignored = 0;  ///< on channels the report does not use
  /// Events whose payload GuardedDecode refused (or whose `robot` field
  /// disagrees with the channel's R<i>), per channel.
  std::map<std::string, int64_t> rejected_by_channel;
  /// Damage to the file's framing (LogWalkSummary::problems); empty for a whole log.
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

/// Decodes an R<i>.IMAGE event as both passes do: GuardedDecode accepts it and
/// its `robot` is the channel's. False otherwise (`*frame` is then unspecified).
bool DecodeFrameEvent(const void* data, int32_t size, int channel_robot, omniform_msgs::frame_t* frame);

}  // namespace omniform::report
