#include "omniform/bridge/command_watchdog.h"

#include <stdexcept>
#include <string>

namespace omniform::bridge {

CommandWatchdog::CommandWatchdog(int64_t timeout_us) : timeout_us_(timeout_us) {
  if (timeout_us <= 0) {
    throw std::invalid_argument("CommandWatchdog: timeout must be > 0 us, got " + std::to_string(timeout_us));
  }
}

CommandWatchdog::Event CommandWatchdog::Feed(int64_t now_us) {
  const bool was_expired = state_ == State::kExpired;
  last_feed_us_ = now_us;
  state_ = State::kDriving;
  return was_expired ? Event::kResumed : Event::kNone;
}

CommandWatchdog::Event CommandWatchdog::Check(int64_t now_us) {
  if (state_ != State::kDriving || now_us < deadline_us()) return Event::kNone;
  state_ = State::kExpired;
  ++expirations_;
  return Event::kExpired;
}

}  // namespace omniform::bridge
