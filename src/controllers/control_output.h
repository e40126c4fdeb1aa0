#pragma once
// Private helpers every law uses to build its ControlOutput.

#include <cmath>
#include <limits>

#include "omniform/controllers/controller_types.h"

namespace omniform::controllers::internal {

inline ControlOutput Singular() {
  return {ControlStatus::kSingular, {}, std::numeric_limits<double>::infinity()};
}

inline ControlOutput Invalid() {
  return {ControlStatus::kInvalidState, {}, std::numeric_limits<double>::infinity()};
}

/// A computed command, or kInvalidState (zero command) if any input was not
/// finite — NaN propagates into the command, so one check at the end covers them.
inline ControlOutput Finish(const VelocityCommand& command, double condition_number) {
  if (!std::isfinite(command.v) || !std::isfinite(command.omega)) {
    return {ControlStatus::kInvalidState, {}, condition_number};
  }
  return {ControlStatus::kOk, command, condition_number};
}

inline bool IsUsableDistance(double distance, const SingularityParams& singularity) {
  return distance >= singularity.min_separation;  // false for NaN as well
}

}  // namespace omniform::controllers::internal
