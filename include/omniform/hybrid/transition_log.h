#pragma once
// The record of a hybrid automaton's transitions, for R<i>.MODE (DESIGN.md,
// "Hybrid modes") and for replay. Times in seconds of the run's clock.

#include <cstddef>
#include <deque>
#include <limits>
#include <string>
#include <vector>

namespace omniform::hybrid {

/// Why a transition happened.
enum class TransitionCause {
  kInitial,    ///< The first Step entered the initial configuration.
  kGuard,      ///< A guarded transition fired; `guard` is its name.
  kInvariant,  ///< A mode's invariant failed; `guard` is "invariant:<mode>".
};

/// One transition, stamped with the time passed to Step.
struct TransitionRecord {
  double time_s = 0.0;
  std::string from_leaf;  ///< Path of the leaf left, e.g. "formation/sbc"; "" for kInitial.
  std::string to_leaf;    ///< Path of the leaf entered.
  std::string guard;      ///< Guard name, "invariant:<mode>" or "initial".
  TransitionCause cause = TransitionCause::kGuard;
  /// Value the caller attaches (the controller: Lyapunov V of eq. 23); NaN if none.
  double value = std::numeric_limits<double>::quiet_NaN();
};

/// "t=1.250 s formation/sbc -> formation/sdoc [obstacle_near] value=0.42".
std::string FormatTransitionRecord(const TransitionRecord& record);

/// A bounded FIFO of records: when full, the oldest record is dropped and
/// counted, so a robot that runs for hours with nobody draining stays bounded.
class TransitionLog {
 public:
  /// Precondition: capacity >= 1 (checked by the automaton's builder).
  explicit TransitionLog(size_t capacity) : capacity_(capacity) {}

  void Append(TransitionRecord record);
  /// Returns the held records, oldest first, and empties the log.
  std::vector<TransitionRecord> Drain();
  size_t Size() const { return records_.size(); }
  size_t Capacity() const { return capacity_; }
  /// Records dropped because the log was full, since construction.
  size_t DroppedCount() const { return dropped_count_; }

 private:
  size_t capacity_;
  size_t dropped_count_ = 0;
  std::deque<TransitionRecord> records_;
};

}  // namespace omniform::hybrid
