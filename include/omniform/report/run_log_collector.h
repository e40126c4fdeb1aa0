#pragma once
// A run's RunLog (run_log.h) filled in memory from the bus while the run goes,
// for the metrics of a run without a log file (formation_sim --metrics FILE;
// formation_sweep). What it keeps is what ReadRunLog() keeps from a log of the
// same run — the same channels, the same reduction of frames and detections,
// the same `robot` check — so that ComputeRunMetrics() gives the same numbers
// from either.
//
// @system RunLogCollector
// @input  R<i>.POSE_TRUTH, R<i>.CMD, R<i>.MODE, R<i>.LEADER_ESTIMATE,
//         R<i>.IMAGE (utime and robot only), R<i>.DETECTIONS (reduced) for
//         each robot i given; TEAM.FORMATION, TEAM.POSE, SIM.CLOCK,
//         SIM.OBJECT_TRUTH, SIM.RUN_INFO (the first)
// @output RunLog, once stopped
// @endsystem
//
// Differences from a log read back: messages arrive decoded (the bus counts
// what it could not decode, Bus::decode_counters(), so `rejected_by_channel`
// only counts messages whose `robot` is not their channel's), `path` is empty,
// there is no framing damage and `events_ignored` is 0. Every vector is in the
// order the collector received the messages; times are their own `utime`.
// Memory: a few hundred bytes per robot per control tick (no pixels).
#include <vector>

#include "omniform/agents/bus.h"
#include "omniform/agents/clock.h"
#include "omniform/agents/live_object.h"
#include "omniform/report/run_log.h"

namespace omniform::report {

class RunLogCollector final : public agents::LiveObject {
 public:
  /// Subscribes to the channels above for robots `robots` (ids).
  RunLogCollector(agents::Bus& bus, agents::Clock& clock, const std::vector<int>& robots);
  ~RunLogCollector() override;

  /// Waits until every message published before the call has been taken (over
  /// LCM, after 100 ms for the dispatch thread to hand them over), at most
  /// `timeout_s` of wall time; false if that was not enough or the collector
  /// is not running. Call after the producers stopped, before Stop().
  bool Drain(double timeout_s = 60.0);

  /// What was collected. Precondition: Stop() was called (the collector's
  /// thread is joined, so the log is no longer written).
  const RunLog& log() const;

 private:
  template <typename Message>
  void Keep(const Message& message, int channel_robot, const std::string& channel, std::vector<Message>* into);

  RunLog log_;
};

}  // namespace omniform::report
