#include "omniform/hybrid/hysteresis.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace omniform::hybrid {

Hysteresis::Hysteresis(double low, double high, HysteresisSense sense, bool initially_on)
    : low_(low), high_(high), sense_(sense), on_(initially_on) {
  if (!std::isfinite(low) || !std::isfinite(high) || !(low < high)) {
    throw std::invalid_argument("Hysteresis: thresholds low=" + std::to_string(low) +
                                " high=" + std::to_string(high) +
                                "; expected finite values with low < high");
  }
}

bool Hysteresis::Update(double x) {
  const bool below = x < low_;   // False for NaN, as is `above`.
  const bool above = x > high_;
  if (sense_ == HysteresisSense::kOnBelowLow) {
    if (below) on_ = true;
    if (above) on_ = false;
  } else {
    if (above) on_ = true;
    if (below) on_ = false;
  }
  return on_;
}

}  // namespace omniform::hybrid
