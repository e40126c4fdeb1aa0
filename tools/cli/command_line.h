// What every omniform tool does with its command line (DESIGN.md "Command-
// line tools"): cv::CommandLineParser underneath, plus what it does not do:
// `--key value` as well as `--key=value`; an unknown option, a positional
// argument more than the keys declare, or a value that does not parse as the
// option's default does (a numeric default takes only a finite number:
// `--seed abc`, `--duration 3x`) is an error (exit 2, `TOOL: …`) rather than
// silently read as 0 or ignored. Integers and ranges are the tool's to check.
#pragma once

#include <opencv2/core/utility.hpp>

#include <memory>
#include <set>
#include <string>
#include <vector>

namespace omniform::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitRunFailed = 1;
inline constexpr int kExitBadInput = 2;

/// Parses `argv` against cv::CommandLineParser `keys`. An option whose
/// default is `false` or `true` is a flag (`--quiet`); every other option
/// takes a value (`--log run.lcm` or `--log=run.lcm`). Call Ok() before reading.
class CommandLine {
 public:
  CommandLine(int argc, const char* const* argv, const std::string& keys, const std::string& about);

  /// False after an unknown option, a missing argument or --help; the reason
  /// is printed and ExitCode() says what to return.
  bool Ok();
  int ExitCode() const { return exit_code_; }

  cv::CommandLineParser& parser() { return *parser_; }
  bool Has(const std::string& key) const { return parser_->has(key); }
  template <typename T>
  T Get(const std::string& key) const { return parser_->get<T>(key); }
  /// The n-th positional argument, or "" when absent.
  std::string Positional(int n) const;
  /// Whether `--key` was given on the command line (not just defaulted).
  bool Given(const std::string& key) const { return given_.count(key) != 0; }
  /// The program's name as the messages print it ("formation_sim").
  const std::string& program() const { return program_; }

 private:
  std::vector<std::string> normalized_;
  std::vector<const char*> argv_;
  std::unique_ptr<cv::CommandLineParser> parser_;
  std::string program_;
  std::set<std::string> given_;
  std::string error_;
  bool help_ = false;
  int exit_code_ = kExitOk;
};

}  // namespace omniform::cli
