#pragma once
// Private to src/config: the parsed document shared by ConfigNode and
// ConfigReader, and the text helpers of their messages.

#include <map>
#include <set>
#include <string>

#include <opencv2/core.hpp>

#include "omniform/config/config_node.h"

namespace omniform::config {

struct ConfigNode::Document {
  std::string name;
  cv::FileStorage storage;
  // Keys asked for, per map path: whatever is not in here is unknown.
  std::map<std::string, std::set<std::string>> asked;
};

namespace internal {

/// A number as messages print it (up to 10 significant digits).
std::string FormatNumber(double value);
/// A string value without the trailing " # comment" that OpenCV keeps in
/// block-style plain strings (so a string value cannot contain " #").
std::string StringValue(const cv::FileNode& node);
/// How a found value is named in "expected …, got …": `-1`, `the string "x"`, `a map`.
std::string DescribeValue(const cv::FileNode& node);
/// "a.b" from "a" and "b"; "b" from "" and "b".
std::string ChildPath(const std::string& path, const std::string& key);
/// "a[2]".
std::string IndexPath(const std::string& path, std::size_t index);

}  // namespace internal
}  // namespace omniform::config
