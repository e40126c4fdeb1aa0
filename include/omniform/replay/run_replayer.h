#pragma once
// ReplayRun: re-runs perception, estimation and control of a logged run on
// its logged frames, as fast as the nodes answer (formation_replay).
//
// Each replayed robot gets the same nodes::RobotNode as formation_sim
// --inproc builds (default options), but on a private memq:// Bus of its own
// with its own SimulatedClock (Bus::DriveClock). Separate buses are what
// makes the replay deterministic: the one place where the live agents of
// different robots race is TEAM.FORMATION, which robot 1's Coordinator
// publishes from its own thread and a follower's controller applies whenever
// its mailbox delivers it (formation/controller_agents.cc, OnFormation), so
// the frame at which a follower switches shape depends on thread timing.
// Here nothing crosses between robots except what the replayer hands over,
// in the order the log recorded:
//
//   per closed tick k of the log, for every replayed robot i:
//     SIM.CLOCK(k)                        (advances robot i's clock first)
//     R<j>.HEARTBEAT of every other robot j: its latest logged before tick k
//                                         (a RUNNING stand-in where none is)
//     TEAM.FORMATION, follower i only:    the logged one in force when i answered
//                                         frame k (LoggedRun::formation_in_force),
//                                         when it differs from what i has
//     R<j>.DETECTIONS(k):                 every other robot's, as logged (robot 1's team
//                                         localizer; a follower's observer: its leaders' view of it)
//     R<i>.IMAGE(k)                       read back from the log
//   then wait until every fed robot's answer to tick k is in, or
//   answer_timeout_s passes (counted as unanswered).
//
// What the replayer waits for costs wall time only where an answer can come
// (DESIGN.md "Logs and replay"): a robot fed tick k with every input is waited
// for until its R<i>.CMD of k is in. A robot whose inputs of tick k the log
// lacks — another robot's R<j>.DETECTIONS of k did not decode or is not
// there, which a follower's observer waits for (leader_observer.h) — is
// waited for until its own R<i>.DETECTIONS of k is in (its perception took
// the frame, so the next tick's inputs find it in step), not for a command
// that may come only with the next tick's inputs; such ticks are listed in
// ReplayResult::inputs_missing. A frame the log refuses (LoggedRun::
// refused_frames, or one GuardedDecode rejects) is not fed and not waited
// for. A robot that still leaves kUnansweredBeforeUnresponsive ticks
// unanswered (in all, not in a row) is declared unresponsive and not waited
// for again, though still fed: a robot that never answers costs at most that
// many timeouts, whatever the length of the log.
//
// Heartbeats: since commit 9a583e2 a follower drops a leader it has not heard
// on R<i>.HEARTBEAT for run.teammate_lost_after seconds of the *wall* clock
// (formation/controller_agents.cc, LostLeaders); a replay runs at its own
// pace, so the heartbeats are re-published every tick. A live run in which a
// leader was lost that way (a timing fact, not a function of the frames) does
// not replay identically, and shows as a difference.
//
// A node gets nothing else from outside: not POSE_TRUTH, not the other
// robots' CMDs (its LeaderObserver reads its own R<i>.CMD, which its own
// controller publishes on its bus). Robot 1's replayed TEAM.FORMATION is
// collected and compared, not forwarded; followers always switch shape on the
// logged formation at the logged frame. The same holds with a subset of robots
// (`robots`): the others' logged outputs are the inputs.
#include <cstdint>
#include <functional>
#include <map>
#include <vector>

#include "omniform/config/scenario_config.h"
#include "omniform/replay/logged_run.h"
#include "omniform/replay/output_comparison.h"
#include "omniform/replay/run_outputs.h"

namespace omniform::replay {

/// Unanswered ticks after which a robot is not waited for any more.
inline constexpr int kUnansweredBeforeUnresponsive = 3;

struct ReplayOptions {
  std::vector<int> robots;          ///< robots to re-run; empty: every robot of the scenario
  int64_t max_ticks = -1;           ///< at most this many ticks; ≤ 0: all
  double answer_timeout_s = 10.0;   ///< wall seconds to wait for a robot's answer to a tick
  /// Called after each tick with (ticks done, ticks in the log), on the calling thread.
  std::function<void(int64_t, int64_t)> progress;
};

struct ReplayResult {
  RunOutputs outputs;               ///< what the replayed nodes published
  ComparisonScope scope;            ///< per robot, the ticks fed to it
  /// Robot → ticks whose awaited answer did not come within answer_timeout_s.
  std::map<int, std::vector<int64_t>> unanswered;
  /// Robot → the tick from which it was not waited for (kUnansweredBeforeUnresponsive).
  std::map<int, int64_t> unresponsive_from;
  /// Robot → ticks fed without some other robot's R<j>.DETECTIONS (not in the
  /// log or not decodable): their CMD was not waited for.
  std::map<int, std::vector<int64_t>> inputs_missing;
  /// Robot → ticks whose logged JPEG frame does not decode, in a log whose
  /// frames the recorder encoded (LoggedRun::frames_lossy): damage, since the
  /// recorder writes decodable JPEG only.
  std::map<int, std::vector<int64_t>> undecodable_frames;
  int64_t ticks_replayed = 0;
  int64_t first_open_tick = -1;     ///< the tick the log ends inside of (not replayed), -1 if none
  int64_t frames_fed = 0;
  int64_t frames_unreadable = 0;    ///< indexed, but could not be read back
  int64_t formations_relayed = 0;
  uint64_t handler_errors = 0;      ///< exceptions escaped the replayed agents' handlers
  double wall_seconds = 0.0;
};

/// Replays `log` with the nodes of `scenario`. Throws std::invalid_argument
/// for a robot not in the scenario (and what RobotNode throws for bad
/// settings); everything that goes wrong at run time is in the result.
ReplayResult ReplayRun(const LoggedRun& log, const config::ScenarioConfig& scenario, const ReplayOptions& options);

}  // namespace omniform::replay
