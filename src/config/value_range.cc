#include "omniform/config/value_range.h"

#include <cmath>

#include "config_document.h"

namespace omniform::config {

using internal::FormatNumber;

bool Range::Contains(double value) const {
  if (min_open ? !(value > min) : !(value >= min)) return false;
  if (max_open ? !(value < max) : !(value <= max)) return false;
  return true;
}

std::string Range::Describe() const {
  const bool has_min = std::isfinite(min);
  const bool has_max = std::isfinite(max);
  if (has_min && has_max) {
    return std::string("in ") + (min_open ? "(" : "[") + FormatNumber(min) + ", " +
           FormatNumber(max) + (max_open ? ")" : "]");
  }
  if (has_min) return std::string(min_open ? "> " : ">= ") + FormatNumber(min);
  if (has_max) return std::string(max_open ? "< " : "<= ") + FormatNumber(max);
  return "";
}

}  // namespace omniform::config
