// Small helpers shared by the runtime tests.
#pragma once

#include <chrono>
#include <functional>
#include <thread>

namespace omniform::testing {

/// Polls `done` every millisecond for up to `timeout_s`; true if it became true.
inline bool WaitFor(const std::function<bool()>& done, double timeout_s = 10.0) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

}  // namespace omniform::testing
