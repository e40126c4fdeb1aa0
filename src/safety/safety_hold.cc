#include "omniform/safety/safety_hold.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace omniform::safety {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void Check(bool ok, const char* field, const char* expected, double value) {
  if (ok) return;
  std::ostringstream message;
  message << "SafetyHoldParams." << field << ": expected " << expected << ", got " << value;
  throw std::invalid_argument(message.str());
}

}  // namespace

void ValidateSafetyHoldParams(const SafetyHoldParams& params) {
  Check(std::isfinite(params.hold_after) && params.hold_after > 0, "hold_after", "a number > 0", params.hold_after);
  Check(std::isfinite(params.min_speed) && params.min_speed > 0, "min_speed", "a number > 0", params.min_speed);
  Check(params.speed_fraction > 0 && params.speed_fraction < 1, "speed_fraction", "a number in (0, 1)",
        params.speed_fraction);
}

SafetyHoldParams SafetyHoldParamsFor(double gamma) {
  Check(std::isfinite(gamma) && gamma > 0, "hold_after", "3 / gamma with gamma > 0; gamma", gamma);
  SafetyHoldParams params;
  params.hold_after = 3.0 / gamma;
  return params;
}

SafetyHold::SafetyHold(const SafetyHoldParams& params) : params_(params), held_from_(kNaN) {
  ValidateSafetyHoldParams(params_);
}

double SafetyHold::Update(double time_s, const SafetyReport& report) {
  const double nominal = std::abs(report.nominal.v);
  const bool held = std::isfinite(time_s) && report.outcome != SafetyOutcome::kPassed && nominal >= params_.min_speed &&
                    std::abs(report.command.v) < params_.speed_fraction * nominal;
  if (!held) {
    held_from_ = kNaN;
    return kNaN;
  }
  if (!std::isfinite(held_from_)) held_from_ = time_s;
  if (time_s - held_from_ < params_.hold_after || !std::isfinite(report.binding_bearing)) return kNaN;
  held_from_ = time_s;  // named once; a hold that goes on is named again after hold_after
  return report.binding_bearing;
}

}  // namespace omniform::safety
