#pragma once
// CommandHistory: the commands a robot's controller sent its truck, by the
// run's clock, and which of them was in force over an interval — the input
// u of the leader observer's transition (§V-A, eq. 29) and the odometry
// with which the obstacle memory moves what it saw (docs/DESIGN.md).
//
// A command is in force from its utime until the next one, or until it is
// stale_age old: then the truck has stopped (its watchdog's reading of a
// silent controller, and what the EKF must assume). Before the first
// command the truck stands still.
//
// Units: microseconds of the run's clock; seconds for durations.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <utility>
#include <vector>

#include "omniform/estimators/leader_ekf.h"

namespace omniform::estimators {

/// (duration s, the command held for it), in time order.
using CommandPieces = std::vector<std::pair<double, FollowerCommand>>;

class CommandHistory {
 public:
  /// `stale_age_us` > 0; `capacity` >= 1 bounds the commands kept while no
  /// one asks for them (vision not started yet). Throws std::invalid_argument.
  explicit CommandHistory(int64_t stale_age_us, std::size_t capacity = 64);

  /// Adds a command (usually the newest; a reordered one goes to its place).
  /// The caller refuses non-finite ones.
  void Add(int64_t utime, const FollowerCommand& command);
  /// The command in force at `utime`: a stop when none is, or it is stale.
  FollowerCommand At(int64_t utime) const;
  /// The pieces of [from, to] (from < to): a break at every command taking
  /// effect inside and every command running stale inside. Commands before
  /// the one in force at `to` are forgotten.
  CommandPieces Pieces(int64_t from, int64_t to);
  /// Forgets the commands before the one in force at `utime`.
  void ForgetBefore(int64_t utime);
  std::size_t size() const { return commands_.size(); }

 private:
  struct TimedCommand {
    int64_t utime = 0;
    FollowerCommand command;
  };
  int64_t stale_age_us_;
  std::size_t capacity_;
  std::deque<TimedCommand> commands_;  // by utime
};

}  // namespace omniform::estimators
