#include "cli/command_line.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <cstdio>
#include <regex>
#include <set>

namespace omniform::cli {

namespace {

enum class ValueKind { kText, kNumber };

struct KeySpec {
  std::set<std::string> flags;   // take no argument
  std::set<std::string> valued;  // take one argument
  std::map<std::string, ValueKind> kinds;  // of the valued ones, by their default
  int positionals = 0;
};

// What a default says the option takes: "30" or "-1.5" a finite number
// (the tool checks integers and ranges itself), anything else text.
ValueKind KindOf(const std::string& default_value) {
  if (default_value.empty()) return ValueKind::kText;
  char* end = nullptr;
  std::strtod(default_value.c_str(), &end);
  return *end == '\0' ? ValueKind::kNumber : ValueKind::kText;
}

// "" when `text` is a whole value of `kind`, else what was expected.
std::string Mismatch(ValueKind kind, const std::string& text) {
  if (kind == ValueKind::kText) return "";
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(value)) return "expected a number";
  return "";
}

// Reads cv::CommandLineParser's "{name alias | default | help}" blocks.
KeySpec ParseKeys(const std::string& keys) {
  KeySpec spec;
  const std::regex block(R"(\{([^|}]*)\|([^|}]*)\|([^}]*)\})");
  for (auto it = std::sregex_iterator(keys.begin(), keys.end(), block); it != std::sregex_iterator(); ++it) {
    const std::string names = (*it)[1].str();
    std::string default_value = (*it)[2].str();
    default_value.erase(0, default_value.find_first_not_of(' '));
    default_value.erase(default_value.find_last_not_of(' ') + 1);
    if (!names.empty() && names.find_first_not_of(' ') != std::string::npos &&
        names[names.find_first_not_of(' ')] == '@') {
      ++spec.positionals;
      continue;
    }
    const bool flag = default_value == "false" || default_value == "true";
    size_t pos = 0;
    while (pos < names.size()) {
      const size_t start = names.find_first_not_of(' ', pos);
      if (start == std::string::npos) break;
      const size_t end = names.find(' ', start);
      const std::string name = names.substr(start, end - start);
      (flag ? spec.flags : spec.valued).insert(name);
      if (!flag) spec.kinds[name] = KindOf(default_value);
      pos = end == std::string::npos ? names.size() : end;
    }
  }
  return spec;
}

}  // namespace

CommandLine::CommandLine(int argc, const char* const* argv, const std::string& keys,
                         const std::string& about) {
  program_ = argc > 0 ? argv[0] : "omniform";
  program_ = program_.substr(program_.find_last_of('/') + 1);
  const KeySpec spec = ParseKeys(keys);
  normalized_.push_back(argc > 0 ? argv[0] : "omniform");
  int positionals = 0;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.size() > 1 && arg[0] == '-' && !(arg.size() > 1 && std::isdigit(static_cast<unsigned char>(arg[1])))) {
      const std::string body = arg.substr(arg.find_first_not_of('-'));
      const std::string name = body.substr(0, body.find('='));
      if (name == "help" || name == "h" || name == "?" || name == "usage") {
        help_ = true;
      } else if (spec.flags.count(name) != 0) {
        given_.insert(name);
        if (body.find('=') != std::string::npos && error_.empty()) {
          error_ = "option --" + name + " takes no value";
        }
      } else if (spec.valued.count(name) != 0) {
        given_.insert(name);
        if (body.find('=') == std::string::npos) {
          if (i + 1 >= argc) {
            if (error_.empty()) error_ = "option --" + name + " needs a value";
          } else {
            arg = "--" + name + "=" + argv[++i];
          }
        }
        const size_t equals = arg.find('=');
        const std::string value = equals == std::string::npos ? "" : arg.substr(equals + 1);
        const std::string mismatch = Mismatch(spec.kinds.at(name), value);
        if (!mismatch.empty() && error_.empty()) error_ = "--" + name + " '" + value + "': " + mismatch;
      } else if (error_.empty()) {
        error_ = "unknown option " + arg;
      }
    } else if (++positionals > spec.positionals && error_.empty()) {
      error_ = "unexpected argument '" + arg + "'";
    }
    normalized_.push_back(arg);
  }
  for (const std::string& a : normalized_) argv_.push_back(a.c_str());
  parser_ = std::make_unique<cv::CommandLineParser>(static_cast<int>(argv_.size()), argv_.data(), keys);
  parser_->about(about);
}

bool CommandLine::Ok() {
  if (help_) {
    parser_->printMessage();
    exit_code_ = kExitOk;
    return false;
  }
  if (!error_.empty()) {
    std::fprintf(stderr, "%s: %s (see --help)\n", program_.c_str(), error_.c_str());
    exit_code_ = kExitBadInput;
    return false;
  }
  if (!parser_->check()) {
    parser_->printErrors();
    exit_code_ = kExitBadInput;
    return false;
  }
  return true;
}

std::string CommandLine::Positional(int n) const {
  return parser_->get<std::string>(n);
}

}  // namespace omniform::cli
