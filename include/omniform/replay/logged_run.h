#pragma once
// LoggedRun: a run's LCM log (formation_sim --log), indexed for replay.
//
// One pass over the log (LogEventReader, robust to damage) keeps:
//  - SIM.RUN_INFO (the scenario's YAML text, seed, duration, time mode);
//  - the ticks, in log order, each with its SIM.CLOCK bytes and the byte
//    offset of every robot's R<i>.IMAGE of that tick (frames are read again
//    when replayed, never held: a minute of three robots is 2 GB of YUYV);
//  - the nodes' outputs (RunOutputs) to compare the replay against;
//  - what a replayed robot gets from other robots: each R<i>.DETECTIONS as
//    published (robot 1's team localizer reads all robots'), and every
//    TEAM.FORMATION with its place in the log;
//  - per tick, each robot's latest R<i>.HEARTBEAT logged before it (a
//    follower drops a leader it has not heard from for
//    run.teammate_lost_after seconds of the wall clock);
//  - for every follower j and tick k, which TEAM.FORMATION was in force
//    when j's controller answered frame k (formation_in_force): the last one
//    logged that was decided on a frame before k, the rule FollowerController
//    applies (robot 1's command of frame k waits for the coordinator's
//    decision on it, so the live run obeyed it whatever its timing). Not
//    so where robot 1 is not waited for (its link faulted or lost, a
//    lockstep deadline passed, real-time runs): a follower that had
//    answered later frames than the decision's switched after its latest,
//    which the log does not say; such runs do not replay bit-identically.
//
// A tick is `closed` when a later SIM.CLOCK follows it in the log: the
// simulator stepped, so every command of the tick had come in (or its
// deadline passed). A log cut inside a tick leaves that tick open.
//
// Frames logged lossy: a log of formation_sim --log-frames jpeg holds JPEG
// frames while the robots saw the raw ones (SIM.RUN_INFO's frame_format says
// what the bus carried). The replayed perception then works on the decoded
// JPEG, not on what the live perception saw, so the replay's outputs are not
// comparable with the log's bit for bit (DESIGN.md "Logs and replay").
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "omniform/messages/messages.h"
#include "omniform/replay/run_outputs.h"

namespace omniform::replay {

struct LoggedTick {
  int64_t tick = 0;
  int64_t utime = 0;                    ///< µs of the run's clock
  bool running = true;                  ///< false on the simulator's last SIM.CLOCK
  bool closed = false;                  ///< a later SIM.CLOCK follows in the log
  std::vector<uint8_t> clock_bytes;     ///< the SIM.CLOCK message as logged
  std::map<int, int64_t> image_offsets;                    ///< robot → byte offset of its R<i>.IMAGE event
  std::map<int, std::vector<uint8_t>> detections_bytes;    ///< robot → its R<i>.DETECTIONS as logged
  /// robot → its latest R<i>.HEARTBEAT logged before this tick's SIM.CLOCK.
  std::map<int, std::vector<uint8_t>> heartbeat_bytes;
};

struct LoggedFormation {
  int64_t event_index = 0;              ///< position in the log (0 = first event)
  std::vector<uint8_t> bytes;           ///< as logged
  omniform_msgs::formation_t message;
};

struct LoggedRun {
  std::string path;
  std::optional<omniform_msgs::run_info_t> run_info;
  std::vector<LoggedTick> ticks;        ///< in log order
  RunOutputs outputs;                   ///< what the live nodes published
  std::vector<LoggedFormation> formations;  ///< every TEAM.FORMATION, in log order
  /// (follower, tick) → index into `formations` of the one in force when the
  /// follower answered that frame; absent while none had come.
  std::map<std::pair<int, int64_t>, size_t> formation_in_force;
  /// Robots seen on R<i>.IMAGE.
  std::vector<int> robots;
  bool ended = false;                   ///< the simulator's last SIM.CLOCK (running = false) is in the log

  int64_t events_read = 0;
  int64_t rejected = 0;                 ///< messages GuardedDecode refused, on channels replay reads
  std::map<std::string, int64_t> rejected_by_channel;  ///< the same, by channel
  int64_t jpeg_frames = 0;              ///< R<i>.IMAGE messages logged as FORMAT_JPEG
  /// JPEG frames logged of a run whose bus carried raw frames (see the top).
  bool frames_lossy = false;
  /// robot → ticks of R<i>.IMAGE messages that decode but are damaged: the
  /// tick they name is not in the log, or their utime is not that tick's
  /// SIM.CLOCK time (the simulator stamps a frame with its tick's time).
  /// Such a frame is not replayed — a node would not answer it, or answer
  /// another tick — so it costs the replay no waiting.
  std::map<int, std::vector<int64_t>> refused_frames;
  std::vector<std::string> problems;    ///< damage to the framing (LogEventReader::problems)

  /// Whole: no damage, nothing rejected or refused, and the run's end is in the log.
  bool Complete() const { return problems.empty() && rejected == 0 && refused_frames.empty() && ended; }
  /// The tick numbered `tick`, or nullptr.
  const LoggedTick* FindTick(int64_t tick) const;
};

/// Reads and indexes the log at `path`. Throws LogReadError when the file
/// is missing or unreadable, or holds no readable event; other damage goes to
/// `problems` (and leaves the affected ticks open or incomplete).
LoggedRun ReadLoggedRun(const std::string& path);

}  // namespace omniform::replay
