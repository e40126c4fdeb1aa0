#include "omniform/config/config_reader.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <regex>
#include <sstream>

#include "config_document.h"

namespace omniform::config {
namespace {

using internal::ChildPath;
using internal::IndexPath;

std::string Found(const cv::FileNode& node) { return internal::DescribeValue(node); }

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// OpenCV keeps both copies of a repeated key; a repeated key is almost always
// a pasting mistake, so it is rejected before anything is read.
void CheckDuplicates(const std::string& name, const cv::FileNode& node, const std::string& path) {
  if (node.isMap()) {
    std::set<std::string> seen;
    for (cv::FileNodeIterator it = node.begin(); it != node.end(); ++it) {
      const cv::FileNode child = *it;
      const std::string key_path = ChildPath(path, child.name());
      if (!seen.insert(child.name()).second) {
        throw ConfigError(name, key_path, "duplicate key (each key may appear once per map)");
      }
      CheckDuplicates(name, child, key_path);
    }
  } else if (node.isSeq()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      CheckDuplicates(name, node[static_cast<int>(i)], IndexPath(path, i));
    }
  }
}

void CheckAsked(const ConfigNode::Document& document, const cv::FileNode& node,
                const std::string& path) {
  if (node.isMap()) {
    const auto asked = document.asked.find(path);
    const std::set<std::string> none;
    const std::set<std::string>& known = asked == document.asked.end() ? none : asked->second;
    for (cv::FileNodeIterator it = node.begin(); it != node.end(); ++it) {
      const cv::FileNode child = *it;
      const std::string key = child.name();
      if (known.count(key) == 0) {
        std::string detail = "unknown key";
        std::string best;
        std::size_t best_distance = std::max<std::size_t>(2, key.size() / 3) + 1;
        for (const std::string& candidate : known) {
          const std::size_t distance = EditDistance(key, candidate);
          if (distance < best_distance) {
            best_distance = distance;
            best = candidate;
          }
        }
        if (!best.empty()) detail += " (did you mean " + best + "?)";
        if (!known.empty()) {
          detail += "; known keys here: " +
                    std::accumulate(std::next(known.begin()), known.end(), *known.begin(),
                                    [](const std::string& a, const std::string& b) {
                                      return a + ", " + b;
                                    });
        }
        throw ConfigError(document.name, ChildPath(path, key), detail);
      }
      CheckAsked(document, child, ChildPath(path, key));
    }
  } else if (node.isSeq()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      CheckAsked(document, node[static_cast<int>(i)], IndexPath(path, i));
    }
  }
}

}  // namespace

ConfigReader::ConfigReader(std::shared_ptr<ConfigNode::Document> document)
    : document_(std::move(document)) {}

ConfigReader ConfigReader::FromFile(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::exists(path, error)) {
    throw ConfigError(path, "", "cannot read the configuration: no such file");
  }
  if (!std::filesystem::is_regular_file(path, error)) {
    throw ConfigError(path, "", "cannot read the configuration: not a regular file");
  }
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in.good() && !in.eof()) {
    throw ConfigError(path, "", "cannot read the configuration: read error");
  }
  return FromString(text.str(), path);
}

ConfigReader ConfigReader::FromString(const std::string& text, const std::string& name) {
  auto document = std::make_shared<ConfigNode::Document>();
  document->name = name;
  if (text.rfind("%YAML:1.", 0) != 0) {
    throw ConfigError(name, "line 1",
                      "expected the first line to be %YAML:1.0 (OpenCV's YAML reader needs it)");
  }
  try {
    document->storage.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  } catch (const cv::Exception& exception) {
    // OpenCV's parse errors carry "(<line>): <reason>" in the function field.
    static const std::regex kLocated(R"(\((\d+)\): (.*))");
    std::smatch match;
    const std::string located = exception.func;
    if (std::regex_search(located, match, kLocated)) {
      throw ConfigError(name, "line " + match[1].str(), "YAML syntax error: " + match[2].str());
    }
    throw ConfigError(name, "", "YAML syntax error: " + exception.err);
  }
  if (!document->storage.isOpened()) {
    throw ConfigError(name, "", "cannot parse the configuration");
  }
  const cv::FileNode root = document->storage.root();
  if (!root.isMap()) {
    throw ConfigError(name, "", "expected a map of keys at the top level, got " +
                                    (root.empty() ? std::string("an empty document") : Found(root)));
  }
  CheckDuplicates(name, root, "");
  return ConfigReader(std::move(document));
}

ConfigNode ConfigReader::Root() const {
  return ConfigNode(document_, "", document_->storage.root());
}

const std::string& ConfigReader::name() const { return document_->name; }

void ConfigReader::CheckNoUnknownKeys() const {
  CheckAsked(*document_, document_->storage.root(), "");
}

void ConfigReader::Fail(const std::string& key_path, const std::string& detail) const {
  throw ConfigError(document_->name, key_path, detail);
}

}  // namespace omniform::config
