#include "omniform/agents/process.h"

#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <ctime>
#include <mutex>
#include <optional>

namespace omniform::agents {

namespace {

std::mutex g_mutex;
bool g_requested = false;
ExitRequest g_request;
std::atomic<bool> g_requested_flag{false};

sigset_t TerminationSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}

}  // namespace

void BlockTerminationSignals() {
  const sigset_t set = TerminationSignals();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

void RequestExit(int exit_code, const std::string& reason) {
  std::lock_guard lock(g_mutex);
  if (g_requested) return;
  g_requested = true;
  g_request = ExitRequest{exit_code, reason};
  g_requested_flag.store(true);
}

bool ExitRequested() { return g_requested_flag.load(); }

std::optional<ExitRequest> WaitForExitFor(double seconds) {
  const sigset_t set = TerminationSignals();
  const auto start = std::chrono::steady_clock::now();
  // Polls at 20 Hz: RequestExit() comes from agent threads, signals from
  // outside, and both must be seen within well under the 1 s shutdown budget.
  while (!g_requested_flag.load()) {
    timespec poll{0, 50 * 1000 * 1000};
    const int signal_number = sigtimedwait(&set, nullptr, &poll);
    if (signal_number == SIGINT || signal_number == SIGTERM) {
      RequestExit(0, signal_number == SIGINT ? "SIGINT" : "SIGTERM");
      break;
    }
    if (seconds >= 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= seconds) {
      return std::nullopt;
    }
  }
  // A second Ctrl-C during shutdown now takes the default action: the user
  // can always kill a process that does not stop.
  pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  std::lock_guard lock(g_mutex);
  return g_request;
}

ExitRequest WaitForExit(double timeout_s) {
  if (const std::optional<ExitRequest> request = WaitForExitFor(timeout_s)) return *request;
  RequestExit(0, "timeout");
  const sigset_t set = TerminationSignals();
  pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  std::lock_guard lock(g_mutex);
  return g_request;
}

}  // namespace omniform::agents
