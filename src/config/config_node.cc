#include "omniform/config/config_node.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "config_document.h"

namespace omniform::config {
namespace {

using internal::ChildPath;
using internal::IndexPath;
using internal::StringValue;

constexpr double kPi = 3.14159265358979323846;

std::string Found(const cv::FileNode& node) { return internal::DescribeValue(node); }

}  // namespace

ConfigNode::ConfigNode(std::shared_ptr<Document> document, std::string path, cv::FileNode node)
    : document_(std::move(document)), path_(std::move(path)), node_(node) {}

std::string ConfigNode::KeyPath(const std::string& key) const { return ChildPath(path_, key); }

cv::FileNode ConfigNode::Find(const std::string& key) const {
  document_->asked[path_].insert(key);
  if (node_.empty() || !node_.isMap()) return cv::FileNode();
  return node_[key];
}

bool ConfigNode::Has(const std::string& key) const { return !Find(key).empty(); }

void ConfigNode::Fail(const std::string& key, const std::string& detail) const {
  throw ConfigError(document_->name, KeyPath(key), detail);
}

void ConfigNode::RequirePresent(const std::string& key, const std::string& expected) const {
  if (!Has(key)) Fail(key, "required key is missing (expected " + expected + ")");
}

double ConfigNode::Number(const std::string& key, Range range, bool integer) const {
  const cv::FileNode node = Find(key);
  const std::string bounds = range.Describe();
  const std::string expected =
      std::string(integer ? "an integer" : "a number") + (bounds.empty() ? "" : " " + bounds);
  if (!(node.isInt() || (!integer && node.isReal()))) {
    Fail(key, "expected " + expected + ", got " + Found(node));
  }
  const double value = node.isInt() ? static_cast<double>(static_cast<int>(node))
                                     : static_cast<double>(node);
  if (!std::isfinite(value) || !range.Contains(value)) {
    Fail(key, "expected " + expected + ", got " + Found(node));
  }
  return value;
}

double ConfigNode::Double(const std::string& key, double default_value, Range range) const {
  return Has(key) ? Number(key, range, false) : default_value;
}

double ConfigNode::RequiredDouble(const std::string& key, Range range) const {
  const std::string bounds = range.Describe();
  RequirePresent(key, "a number" + (bounds.empty() ? "" : " " + bounds));
  return Number(key, range, false);
}

double ConfigNode::Angle(const std::string& key, double default_rad, Range range_deg) const {
  return Has(key) ? Number(key, range_deg, false) * kPi / 180.0 : default_rad;
}

double ConfigNode::RequiredAngle(const std::string& key, Range range_deg) const {
  return RequiredDouble(key, range_deg) * kPi / 180.0;
}

int ConfigNode::Int(const std::string& key, int default_value, Range range) const {
  return Has(key) ? static_cast<int>(Number(key, range, true)) : default_value;
}

int ConfigNode::RequiredInt(const std::string& key, Range range) const {
  const std::string bounds = range.Describe();
  RequirePresent(key, "an integer" + (bounds.empty() ? "" : " " + bounds));
  return static_cast<int>(Number(key, range, true));
}

bool ConfigNode::Bool(const std::string& key, bool default_value) const {
  const cv::FileNode node = Find(key);
  if (node.empty()) return default_value;
  if (node.isInt() && (static_cast<int>(node) == 0 || static_cast<int>(node) == 1)) {
    return static_cast<int>(node) == 1;
  }
  if (node.isString()) {
    std::string text = StringValue(node);
    std::transform(text.begin(), text.end(), text.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (text == "true") return true;
    if (text == "false") return false;
  }
  Fail(key, "expected true, false, 1 or 0, got " + Found(node));
}

std::string ConfigNode::String(const std::string& key, const std::string& default_value,
                               const std::vector<std::string>& allowed) const {
  return Has(key) ? EnumText(key, allowed) : default_value;
}

std::string ConfigNode::RequiredString(const std::string& key,
                                       const std::vector<std::string>& allowed) const {
  RequirePresent(key, allowed.empty() ? "a string" : "one of " + Join(allowed));
  return EnumText(key, allowed);
}

std::string ConfigNode::EnumText(const std::string& key,
                                 const std::vector<std::string>& names) const {
  const cv::FileNode node = Find(key);
  const std::string expected = names.empty() ? "a string" : "one of " + Join(names);
  if (!node.isString()) Fail(key, "expected " + expected + ", got " + Found(node));
  const std::string text = StringValue(node);
  if (!names.empty() && std::find(names.begin(), names.end(), text) == names.end()) {
    Fail(key, "expected " + expected + ", got \"" + text + "\"");
  }
  return text;
}

std::vector<double> ConfigNode::Numbers(const std::string& key, std::size_t min_count,
                                        std::size_t max_count, Range range, bool integers) const {
  const std::string count = min_count == max_count
                                ? std::to_string(min_count)
                                : std::to_string(min_count) + " to " + std::to_string(max_count);
  const std::string bounds = range.Describe();
  const std::string expected = "a sequence of " + count + (integers ? " integers" : " numbers") +
                               (bounds.empty() ? "" : " " + bounds);
  const cv::FileNode node = Find(key);
  if (node.empty()) Fail(key, "required key is missing (expected " + expected + ")");
  if (!node.isSeq()) Fail(key, "expected " + expected + ", got " + Found(node));
  if (node.size() < min_count || node.size() > max_count) {
    Fail(key, "expected " + expected + ", got " + std::to_string(node.size()) + " elements");
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const cv::FileNode element = node[static_cast<int>(i)];
    const std::string element_path = IndexPath(KeyPath(key), i);
    const bool typed = element.isInt() || (!integers && element.isReal());
    const double value = !typed ? 0.0
                         : element.isInt() ? static_cast<double>(static_cast<int>(element))
                                           : static_cast<double>(element);
    if (!typed || !std::isfinite(value) || !range.Contains(value)) {
      throw ConfigError(document_->name, element_path,
                        std::string("expected ") + (integers ? "an integer" : "a number") +
                            (bounds.empty() ? "" : " " + bounds) + ", got " + Found(element));
    }
    values.push_back(value);
  }
  return values;
}

std::vector<std::string> ConfigNode::Strings(const std::string& key, std::size_t min_count,
                                             std::size_t max_count) const {
  const std::string count = min_count == max_count
                                ? std::to_string(min_count)
                                : std::to_string(min_count) + " to " + std::to_string(max_count);
  const std::string expected = "a sequence of " + count + " strings";
  const cv::FileNode node = Find(key);
  if (node.empty()) Fail(key, "required key is missing (expected " + expected + ")");
  if (!node.isSeq()) Fail(key, "expected " + expected + ", got " + Found(node));
  if (node.size() < min_count || node.size() > max_count) {
    Fail(key, "expected " + expected + ", got " + std::to_string(node.size()) + " elements");
  }
  std::vector<std::string> values;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const cv::FileNode element = node[static_cast<int>(i)];
    if (!element.isString()) {
      throw ConfigError(document_->name, IndexPath(KeyPath(key), i), "expected a string, got " + Found(element));
    }
    values.push_back(StringValue(element));
  }
  return values;
}

ConfigNode ConfigNode::Map(const std::string& key) const {
  const cv::FileNode node = Find(key);
  if (!node.empty() && !node.isMap()) Fail(key, "expected a map, got " + Found(node));
  return ConfigNode(document_, KeyPath(key), node);
}

std::vector<ConfigNode> ConfigNode::Sequence(const std::string& key) const {
  const cv::FileNode node = Find(key);
  std::vector<ConfigNode> elements;
  if (node.empty()) return elements;
  if (!node.isSeq()) Fail(key, "expected a sequence of maps, got " + Found(node));
  for (std::size_t i = 0; i < node.size(); ++i) {
    const cv::FileNode element = node[static_cast<int>(i)];
    const std::string element_path = IndexPath(KeyPath(key), i);
    if (!element.isMap()) {
      throw ConfigError(document_->name, element_path, "expected a map, got " + Found(element));
    }
    elements.push_back(ConfigNode(document_, element_path, element));
  }
  return elements;
}

std::vector<ConfigNode> ConfigNode::RequiredSequence(const std::string& key,
                                                     std::size_t min_count) const {
  const std::string expected = "a sequence of at least " + std::to_string(min_count) + " maps";
  RequirePresent(key, expected);
  std::vector<ConfigNode> elements = Sequence(key);
  if (elements.size() < min_count) {
    Fail(key, "expected " + expected + ", got " + std::to_string(elements.size()));
  }
  return elements;
}

std::string ConfigNode::Join(const std::vector<std::string>& names) {
  std::string joined;
  for (std::size_t i = 0; i < names.size(); ++i) joined += (i == 0 ? "" : "|") + names[i];
  return joined;
}

}  // namespace omniform::config
