#pragma once
// Allowed values of a configuration key: a numeric Range, or the spellings of
// an enum. Used by ConfigNode's getters, whose messages quote Describe().

#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace omniform::config {

/// An interval of allowed numbers, each end open, closed or unbounded.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;  ///< true: min itself is excluded.
  bool max_open = false;  ///< true: max itself is excluded.

  static Range Any() { return {}; }
  static Range Positive() { return {0.0, Range{}.max, true, false}; }       ///< > 0
  static Range NonNegative() { return {0.0, Range{}.max, false, false}; }   ///< >= 0
  static Range AtLeast(double lo) { return {lo, Range{}.max, false, false}; }
  static Range Closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range OpenClosed(double lo, double hi) { return {lo, hi, true, false}; }
  static Range Fraction() { return Closed(0.0, 1.0); }                       ///< [0, 1]
  static Range AngleDegrees() { return Closed(-360.0, 360.0); }  ///< an angle key, one turn either way

  bool Contains(double value) const;
  /// "> 0", ">= 0", "in [0, 1]", "in (0, 60]" or "" for Any().
  std::string Describe() const;
};

/// The spelling of each value of an enum in the YAML, e.g.
/// {{"lockstep", TimeMode::kLockstep}, {"realtime", TimeMode::kRealtime}}.
template <typename E>
using EnumNames = std::vector<std::pair<std::string, E>>;

/// The spelling of `value` in `names` ("?" when absent).
template <typename E>
std::string EnumName(E value, const EnumNames<E>& names) {
  for (const auto& [name, candidate] : names) {
    if (candidate == value) return name;
  }
  return "?";
}

}  // namespace omniform::config
