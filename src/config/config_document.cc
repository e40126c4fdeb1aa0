#include "config_document.h"

#include <sstream>

namespace omniform::config::internal {

std::string FormatNumber(double value) {
  std::ostringstream out;
  out.precision(10);
  out << value;
  return out.str();
}

// OpenCV reads "a: abc  # c" as "abc  # c"; YAML says " #" starts a comment.
std::string StringValue(const cv::FileNode& node) {
  std::string text = node.string();
  for (std::size_t i = 1; i < text.size(); ++i) {
    if (text[i] == '#' && (text[i - 1] == ' ' || text[i - 1] == '\t')) {
      text.erase(i);
      break;
    }
  }
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.pop_back();
  return text;
}

std::string DescribeValue(const cv::FileNode& node) {
  if (node.isInt()) return std::to_string(static_cast<int>(node));
  if (node.isReal()) return FormatNumber(static_cast<double>(node));
  if (node.isString()) return "the string \"" + StringValue(node) + "\"";
  if (node.isMap()) return "a map";
  if (node.isSeq()) return "a sequence";
  return "nothing";
}

std::string ChildPath(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string IndexPath(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

}  // namespace omniform::config::internal
