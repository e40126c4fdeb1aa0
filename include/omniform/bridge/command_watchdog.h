#pragma once
// CommandWatchdog: decides when the truck must stop because the controllers
// have gone quiet (no fresh command for 250 ms ⇒ stop; configs/README.md `bridge`).
// Pure: the caller passes the time (microseconds of a wall clock), so tests
// inject it.
//
// States: kWaiting (no command yet — the truck is held stopped, nothing to
// report), kDriving (the last fresh command is younger than the timeout),
// kExpired (it is older: the truck is stopped). Feed() marks a fresh command;
// Check() is called periodically. An expiry is reported once — Check()
// returns kExpired on the call that sees it and kNone afterwards — and
// counted; the next Feed() returns kResumed.

#include <cstdint>

namespace omniform::bridge {

class CommandWatchdog {
 public:
  enum class State { kWaiting, kDriving, kExpired };
  enum class Event { kNone, kExpired, kResumed };

  /// `timeout_us` > 0; std::invalid_argument otherwise.
  explicit CommandWatchdog(int64_t timeout_us);

  /// A fresh command arrived at `now_us`. kResumed after an expiry.
  Event Feed(int64_t now_us);
  /// kExpired once, when `now_us` is at least timeout after the last Feed.
  Event Check(int64_t now_us);

  State state() const { return state_; }
  /// True when the truck must be stopped (waiting or expired).
  bool stopped() const { return state_ != State::kDriving; }
  /// Times the watchdog fired so far.
  uint64_t expirations() const { return expirations_; }
  int64_t timeout_us() const { return timeout_us_; }
  /// When the current command runs out (meaningful in kDriving).
  int64_t deadline_us() const { return last_feed_us_ + timeout_us_; }

 private:
  int64_t timeout_us_;
  int64_t last_feed_us_ = 0;
  State state_ = State::kWaiting;
  uint64_t expirations_ = 0;
};

}  // namespace omniform::bridge
