// TeammateLiveness: which robots' processes are alive, from their
// R<i>.HEARTBEAT messages (docs/DESIGN.md "Live objects": teammates notice
// a lost robot within 1.5 s). A pure core with no clock of its own: the caller passes wall
// time in microseconds (liveness is a wall-time notion, see HeartbeatAgent).
//
// A robot is lost when it has been silent for longer than `lost_after_us`
// since it was last heard, or since Start() when it was never heard and
// `lost_if_never_heard` is set (a follower whose leader's process never
// came up); a STATE_STOPPING heartbeat makes it lost at once. Hearing it
// again makes it alive again. Not thread-safe: one agent owns it.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace omniform::agents {

struct LivenessParams {
  int64_t lost_after_us = 1000000;  ///< silence after which a robot is lost
  bool lost_if_never_heard = true;  ///< count from Start() for a robot never heard
};

class TeammateLiveness {
 public:
  explicit TeammateLiveness(LivenessParams params = {}) : params_(params) {}

  /// The moment watching began (a robot never heard is silent since then).
  void Start(int64_t now_us) { started_us_ = now_us; }
  /// A heartbeat of `robot` arrived at `now_us`; `stopping` when its state
  /// says the process is shutting down.
  void Heard(int robot, int64_t now_us, bool stopping = false);

  bool Lost(int robot, int64_t now_us) const;
  /// [s] since `robot` was last heard (or since Start()); nothing if it was
  /// never heard and lost_if_never_heard is off.
  std::optional<double> SilentFor(int robot, int64_t now_us) const;
  /// "R2 lost: no heartbeat for 1.2 s" or "R2 lost: its process is stopping".
  std::string Describe(int robot, int64_t now_us) const;

 private:
  struct Robot {
    int64_t last_heard_us = 0;
    bool stopping = false;
  };
  LivenessParams params_;
  std::optional<int64_t> started_us_;
  std::map<int, Robot> robots_;
};

}  // namespace omniform::agents
