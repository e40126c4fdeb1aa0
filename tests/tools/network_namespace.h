// The distributed deployment under test (docs/DESIGN.md "Processes and data
// flow": one process per robot over udpm://), inside a private network
// namespace that the test makes with `unshare -n`: the namespace's own
// loopback, with multicast routed on it, is its only network, so LCM's
// multicast never reaches the host's. Every udpm:// URL of the tests is
// kNamespaceUrl, used only in scripts run by RunInNetworkNamespace.
//
// The scripts are sh: a process started in the background keeps its pid in
// a shell variable and writes its stderr (and, through WaitForNodes, its
// exit status) to files of the test's directory, read back with ReadNode.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tools/tool_runner.h"

namespace omniform::testing {

/// The LCM URL of every process in a test's namespace (ttl=0: not beyond
/// this host; a 4 MB socket buffer for a lockstep tick's burst).
inline const char* const kNamespaceUrl = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";

/// True when this machine lets the test make a private network namespace
/// (root, or unprivileged user namespaces); a test that needs one skips
/// otherwise, with a message that its CMake registration gives ctest as
/// SKIP_REGULAR_EXPRESSION, so that ctest reads "Skipped", not "Passed".
inline bool CanMakeNetworkNamespace() {
  return std::system("unshare -n sh -c 'ip link set lo up' >/dev/null 2>&1") == 0;
}

/// Runs `script` with sh in a fresh private network namespace whose loopback
/// is up first, with multicast routed on it; killed after `timeout_s`.
inline ToolResult RunInNetworkNamespace(const std::string& script, double timeout_s) {
  const std::string network = "ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo && ";
  return RunTool({"/usr/bin/unshare", "-n", "sh", "-c", network + script}, -1, 0, timeout_s);
}

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The last `lines` lines of `text`: what a failure message quotes of a
/// process's stderr.
inline std::string Tail(const std::string& text, int lines = 20) {
  size_t at = text.size();
  if (at > 0 && text[at - 1] == '\n') --at;
  for (int n = 0; n < lines && at != std::string::npos && at > 0; ++n) at = text.rfind('\n', at - 1);
  return at == std::string::npos || at == 0 ? text : text.substr(at + 1);
}

// What a sanitizer build writes when it finds something (AddressSanitizer,
// ThreadSanitizer, UndefinedBehaviorSanitizer): a process whose stderr holds
// one of these did not run clean, whatever its exit code says.
inline void ExpectNoSanitizerReport(const std::string& who, const std::string& stderr_text) {
  for (const char* report : {"ERROR: AddressSanitizer", "WARNING: ThreadSanitizer", "runtime error:"}) {
    EXPECT_EQ(std::string::npos, stderr_text.find(report)) << who << "'s stderr holds a sanitizer report:\n"
                                                           << stderr_text;
  }
}

/// sh: robot `robot`'s formation_node (`bin` the build directory) on
/// `config` over kNamespaceUrl, started in the background, its pid in
/// $node<robot>, its stderr in `log_dir`/node<robot>.err. Its --duration (wall
/// seconds) is its bound: a node never outlives a failed test.
inline std::string BackgroundNode(const std::string& bin, int robot, const std::string& config,
                                  const std::string& log_dir, int max_wall_s = 300) {
  const std::string r = std::to_string(robot);
  return bin + "/formation_node --robot " + r + " " + config + " --duration " + std::to_string(max_wall_s) +
         " --lcm-url '" + kNamespaceUrl + "' --quiet 2>" + log_dir + "/node" + r + ".err & node" + r + "=$!; ";
}

/// sh: waits for each node and keeps its exit status beside its stderr
/// (`log_dir`/node<robot>.rc); the script's own exit status is left to the caller.
inline std::string WaitForNodes(const std::vector<int>& robots, const std::string& log_dir) {
  std::string script;
  for (int robot : robots) {
    const std::string r = std::to_string(robot);
    script += "wait $node" + r + "; echo $? >" + log_dir + "/node" + r + ".rc; ";
  }
  return script;
}

/// sh: waits until `file` holds `text` (a fixed string), the process whose
/// pid is in $`pid_variable` has ended, or `max_s` seconds have passed,
/// whichever comes first.
inline std::string UntilInFile(const std::string& file, const std::string& text, const std::string& pid_variable,
                               int max_s) {
  return "n=0; until grep -qF -- '" + text + "' " + file + " 2>/dev/null || ! kill -0 $" + pid_variable +
         " 2>/dev/null || [ $n -ge " + std::to_string(max_s * 10) + " ]; do sleep 0.1; n=$((n+1)); done; ";
}

/// The exit status sh saw for robot `robot`'s node (128 + N: killed by signal
/// N; -1: none recorded) and what it wrote on stderr.
struct NodeOutcome {
  int exit_code = -1;
  std::string stderr_text;
};

inline NodeOutcome ReadNode(int robot, const std::string& log_dir) {
  NodeOutcome outcome;
  const std::string base = log_dir + "/node" + std::to_string(robot);
  std::ifstream code(base + ".rc");
  if (!(code >> outcome.exit_code)) outcome.exit_code = -1;
  outcome.stderr_text = ReadText(base + ".err");
  return outcome;
}

}  // namespace omniform::testing
