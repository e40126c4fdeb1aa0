#pragma once
// One map of a configuration document, with typed, checked getters; see
// config_reader.h for the document and the quirks of cv::FileStorage handled.
// Angles are read in degrees (keys end in `_deg`) and returned in radians.

#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "omniform/config/config_error.h"
#include "omniform/config/value_range.h"

namespace omniform::config {

class ConfigReader;

/// A map in a configuration document, with the path that leads to it. Cheap
/// to copy; valid as long as its ConfigReader. A node for an absent optional
/// map is empty: every getter returns its default, every required one throws.
class ConfigNode {
 public:
  /// Dotted path of this map ("" for the top level, "robots[2].camera").
  const std::string& path() const { return path_; }
  /// Dotted path of `key` in this map.
  std::string KeyPath(const std::string& key) const;
  /// Whether `key` is present. Counts as asking for it.
  bool Has(const std::string& key) const;

  double Double(const std::string& key, double default_value, Range range = Range::Any()) const;
  double RequiredDouble(const std::string& key, Range range = Range::Any()) const;
  /// Reads `key` (which should end in `_deg`) in degrees, checks it against
  /// `range_deg` and returns radians; `default_rad` is in radians.
  double Angle(const std::string& key, double default_rad, Range range_deg = Range::Any()) const;
  double RequiredAngle(const std::string& key, Range range_deg = Range::Any()) const;
  int Int(const std::string& key, int default_value, Range range = Range::Any()) const;
  int RequiredInt(const std::string& key, Range range = Range::Any()) const;
  /// true/false (any case) or 1/0.
  bool Bool(const std::string& key, bool default_value) const;
  /// A string; when `allowed` is not empty, one of it.
  std::string String(const std::string& key, const std::string& default_value,
                     const std::vector<std::string>& allowed = {}) const;
  std::string RequiredString(const std::string& key,
                             const std::vector<std::string>& allowed = {}) const;

  template <typename E>
  E Enum(const std::string& key, E default_value, const EnumNames<E>& names) const {
    if (!Has(key)) return default_value;
    return EnumFromName(key, names);
  }
  template <typename E>
  E RequiredEnum(const std::string& key, const EnumNames<E>& names) const {
    RequirePresent(key, "one of " + JoinNames(names));
    return EnumFromName(key, names);
  }

  /// A sequence of exactly N numbers, e.g. `distortion: [0, 0, 0, 0]`.
  template <std::size_t N>
  std::array<double, N> Array(const std::string& key, const std::array<double, N>& default_value,
                              Range range = Range::Any()) const {
    if (!Has(key)) return default_value;
    return ToArray<N>(Numbers(key, N, N, range, false));
  }
  /// A sequence of exactly N integers, e.g. `u: [90, 130]`.
  template <std::size_t N>
  std::array<int, N> IntArray(const std::string& key, const std::array<int, N>& default_value,
                              Range range = Range::Any()) const {
    if (!Has(key)) return default_value;
    std::array<int, N> out{};
    const std::vector<double> values = Numbers(key, N, N, range, true);
    for (std::size_t i = 0; i < N; ++i) out[i] = static_cast<int>(values[i]);
    return out;
  }
  /// A required sequence of min_count..max_count numbers.
  std::vector<double> Numbers(const std::string& key, std::size_t min_count,
                              std::size_t max_count, Range range = Range::Any(),
                              bool integers = false) const;

  /// A required sequence of min_count..max_count strings, e.g.
  /// `collar_bands: [red, green]`.
  std::vector<std::string> Strings(const std::string& key, std::size_t min_count,
                                   std::size_t max_count) const;

  /// The map at `key`; absent → an empty node (all defaults).
  ConfigNode Map(const std::string& key) const;
  /// The sequence of maps at `key` (`robots: [{id: 1}, …]`); absent → empty.
  std::vector<ConfigNode> Sequence(const std::string& key) const;
  /// As Sequence(), but the key must be present with at least min_count maps.
  std::vector<ConfigNode> RequiredSequence(const std::string& key, std::size_t min_count = 1) const;

  /// Throws ConfigError for `key` in this map (semantic checks).
  [[noreturn]] void Fail(const std::string& key, const std::string& detail) const;

  /// The parsed document and its bookkeeping; opaque outside config_reader.cc.
  struct Document;

 private:
  friend class ConfigReader;
  ConfigNode(std::shared_ptr<Document> document, std::string path, cv::FileNode node);

  // The value at `key`, asking for it; an empty node when absent.
  cv::FileNode Find(const std::string& key) const;
  void RequirePresent(const std::string& key, const std::string& expected) const;
  double Number(const std::string& key, Range range, bool integer) const;
  std::string EnumText(const std::string& key, const std::vector<std::string>& names) const;

  template <typename E>
  static std::string JoinNames(const EnumNames<E>& names) {
    std::vector<std::string> spelled;
    for (const auto& entry : names) spelled.push_back(entry.first);
    return Join(spelled);
  }
  template <typename E>
  E EnumFromName(const std::string& key, const EnumNames<E>& names) const {
    std::vector<std::string> spelled;
    for (const auto& entry : names) spelled.push_back(entry.first);
    const std::string text = EnumText(key, spelled);
    for (const auto& [name, value] : names) {
      if (name == text) return value;
    }
    return names.front().second;  // unreachable: EnumText checked membership
  }
  template <std::size_t N>
  static std::array<double, N> ToArray(const std::vector<double>& values) {
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = values[i];
    return out;
  }
  static std::string Join(const std::vector<std::string>& names);

  std::shared_ptr<Document> document_;
  std::string path_;
  cv::FileNode node_;  // empty for an absent map
};

}  // namespace omniform::config
