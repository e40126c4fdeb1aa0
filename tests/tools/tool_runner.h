// Runs one of the built tools as a child process, for the tests of exit
// codes, messages and signal handling (DESIGN.md "Contract of the tools").
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace omniform::testing {

struct ToolResult {
  int exit_code = -1;      // -1 when killed by a signal
  int term_signal = 0;
  std::string stderr_text;
  double seconds_after_signal = -1;  // from the signal to the exit
};

/// Starts `args` (args[0] is the executable), optionally sends `signal_number`
/// after `signal_after_s`, and waits at most `timeout_s` (then SIGKILL).
inline ToolResult RunTool(const std::vector<std::string>& args, double signal_after_s = -1,
                          int signal_number = 0, double timeout_s = 30) {
  ToolResult result;
  char stderr_path[] = "/tmp/omniform_tool_stderr_XXXXXX";
  const int fd = mkstemp(stderr_path);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fd, STDERR_FILENO);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ) != 0) {
    result.stderr_text = "cannot spawn " + args[0];
    close(fd);
    return result;
  }
  posix_spawn_file_actions_destroy(&actions);
  const auto start = std::chrono::steady_clock::now();
  auto signalled_at = start;
  bool signalled = false;
  int status = 0;
  for (;;) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!signalled && signal_after_s >= 0 && elapsed >= signal_after_s) {
      kill(pid, signal_number);
      signalled = true;
      signalled_at = std::chrono::steady_clock::now();
    }
    if (elapsed > timeout_s) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      result.stderr_text = "timed out; ";
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (signalled) {
    result.seconds_after_signal =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - signalled_at).count();
  }
  if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.term_signal = WTERMSIG(status);
  close(fd);
  std::ifstream in(stderr_path);
  std::stringstream text;
  text << in.rdbuf();
  result.stderr_text += text.str();
  unlink(stderr_path);
  return result;
}

/// A fresh directory under /tmp, removed by the caller if wanted.
inline std::string MakeTempDir() {
  char path[] = "/tmp/omniform_test_XXXXXX";
  return mkdtemp(path);
}

}  // namespace omniform::testing
