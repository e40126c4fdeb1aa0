#pragma once
// OutputCollector: files what one replayed robot's node publishes on its
// private bus into a shared RunOutputs (private to src/replay).
//
// @system OutputCollector
// @input  R<i>.CMD, R<i>.MODE, R<i>.DETECTIONS, R<i>.OBSTACLE, R<i>.LEADER_ESTIMATE (raw)
// @input  TEAM.FORMATION, TEAM.POSE (raw; robot 1's bus only)
// @input  REPLAY.DRAIN: a marker the replayer publishes after the node stopped;
//         the bus and the mailbox keep order, so when it is handled every
//         output published before it has been filed
// @endsystem
#include <condition_variable>
#include <mutex>
#include <set>

#include "omniform/agents/live_object.h"
#include "omniform/replay/run_outputs.h"

namespace omniform::replay {

inline constexpr const char* kDrainChannel = "REPLAY.DRAIN";

/// What the collectors fill and the replayer waits on.
struct CollectedOutputs {
  std::mutex mutex;
  std::condition_variable changed;  ///< notified after every message filed
  RunOutputs outputs;               ///< guarded by mutex
  std::set<int> drained;            ///< robots whose REPLAY.DRAIN was handled; guarded by mutex
};

class OutputCollector final : public agents::LiveObject {
 public:
  /// `team`: also collect TEAM.FORMATION and TEAM.POSE (robot 1's node publishes them).
  OutputCollector(agents::Bus& bus, agents::Clock& clock, int robot, bool team, CollectedOutputs* store);
  ~OutputCollector() override;

 private:
  void File(const agents::RawMessage& message);

  int robot_;
  CollectedOutputs* store_;
};

}  // namespace omniform::replay
