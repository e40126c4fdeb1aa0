#pragma once
// A checked, typed reader over OpenCV's cv::FileStorage YAML.
//
// Every getter names the key it wants, its type, a default (or that it is
// required) and the range or the set of allowed values. The reader remembers
// the keys asked for in every map, so that once a file has been read,
// CheckNoUnknownKeys() reports any key nobody asked for: a typo is an error,
// never silently ignored. Every error is a ConfigError naming the file, the
// key path (`robots[2].camera.xi`), what was expected and what was found.
//
// cv::FileStorage quirks handled here: YAML has no integer/real distinction
// for us (an integer is accepted where a number is expected, not the other
// way round); there is no boolean type (true/false strings and 0/1 are
// accepted); a quoted "1" is a string; syntax errors arrive as cv::Exception
// and leave as ConfigError; duplicate keys are kept by OpenCV and rejected
// here; OpenCV keeps a trailing `# comment` in a block-style plain string,
// which is cut off here (so a string value cannot contain " #").

#include <memory>
#include <string>

#include "omniform/config/config_error.h"
#include "omniform/config/config_node.h"

namespace omniform::config {

/// One parsed YAML document and the bookkeeping of the keys asked for.
class ConfigReader {
 public:
  /// Reads and parses `path`. Throws ConfigError when the file is missing,
  /// unreadable, not `%YAML:1.0`, malformed, has a duplicate key or is not a
  /// map at the top level.
  static ConfigReader FromFile(const std::string& path);
  /// Parses `text`; `name` stands for the file name in messages.
  static ConfigReader FromString(const std::string& text, const std::string& name);

  /// The top-level map.
  ConfigNode Root() const;
  /// The configuration's name as used in messages.
  const std::string& name() const;
  /// Throws ConfigError naming the first key (in file order) that no getter
  /// asked for, with the closest known key as a hint.
  void CheckNoUnknownKeys() const;
  /// Throws ConfigError for an arbitrary key path (semantic checks).
  [[noreturn]] void Fail(const std::string& key_path, const std::string& detail) const;

 private:
  explicit ConfigReader(std::shared_ptr<ConfigNode::Document> document);
  std::shared_ptr<ConfigNode::Document> document_;
};

}  // namespace omniform::config
