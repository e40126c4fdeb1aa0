#include "cli/command_line.h"

#include <cctype>
#include <cstdio>
#include <regex>
#include <set>

namespace omniform::cli {

namespace {

struct KeySpec {
  std::set<std::string> flags;   // take no argument
  std::set<std::string> valued;  // take one argument
};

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
      continue;  // positional
    }
    const bool flag = default_value == "false" || default_value == "true";
    size_t pos = 0;
    while (pos < names.size()) {
      const size_t start = names.find_first_not_of(' ', pos);
      if (start == std::string::npos) break;
      const size_t end = names.find(' ', start);
      const std::string name = names.substr(start, end - start);
      (flag ? spec.flags : spec.valued).insert(name);
      pos = end == std::string::npos ? names.size() : end;
    }
  }
  return spec;
}

}  // namespace

CommandLine::CommandLine(int argc, const char* const* argv, const std::string& keys,
                         const std::string& about) {
  program_ = argc > 0 ? argv[0] : "omniform";
  const KeySpec spec = ParseKeys(keys);
  normalized_.push_back(program_);
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.size() > 1 && arg[0] == '-' && !(arg.size() > 1 && std::isdigit(static_cast<unsigned char>(arg[1])))) {
      const std::string body = arg.substr(arg.find_first_not_of('-'));
      const std::string name = body.substr(0, body.find('='));
      if (name == "help" || name == "h" || name == "?" || name == "usage") {
        help_ = true;
      } else if (spec.flags.count(name) != 0) {
        if (body.find('=') != std::string::npos && error_.empty()) {
          error_ = "option --" + name + " takes no value";
        }
      } else if (spec.valued.count(name) != 0) {
        if (body.find('=') == std::string::npos) {
          if (i + 1 >= argc) {
            if (error_.empty()) error_ = "option --" + name + " needs a value";
          } else {
            arg = "--" + name + "=" + argv[++i];
          }
        }
      } else if (error_.empty()) {
        error_ = "unknown option " + arg;
      }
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
