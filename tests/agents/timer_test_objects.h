// Live objects the live-object and executor tests share: a ticker, and a
// recorder of the order in which messages and a simulated timer are handled.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "omniform/agents/live_object.h"
#include "omniform/messages/messages.h"

namespace omniform::agents::test_objects {

/// Notes the time of every firing of a timer of `period_us`.
class Ticker : public LiveObject {
 public:
  Ticker(Bus& bus, Clock& clock, int64_t period_us) : LiveObject("ticker", bus, clock) {
    AddTimer(period_us, [this] {
      times_.push_back(NowMicros());
      count_.fetch_add(1);
    });
  }
  ~Ticker() override { Stop(); }
  std::vector<int64_t> times_;  // read only after Stop()
  std::atomic<int> count_{0};
};

/// Handles, in order, the messages on "A" (the first one slowly, so that a
/// backlog builds up) and a timer due at 75 ms of simulated time; says what
/// it did, in order.
class BacklogRecorder : public LiveObject {
 public:
  BacklogRecorder(Bus& bus, Clock& clock) : LiveObject("backlog", bus, clock) {
    Subscribe<omniform_msgs::command_t>("A", [this](const omniform_msgs::command_t& c) {
      if (c.seq == 1) {
        started_.store(true);
        std::this_thread::sleep_for(std::chrono::milliseconds(150));
      }
      Note("message " + std::to_string(c.seq));
    });
    AddTimer(75000, [this] { Note("timer"); }, 75000);
  }
  ~BacklogRecorder() override { Stop(); }
  std::vector<std::string> events() {
    std::lock_guard lock(mutex_);
    return events_;
  }
  std::atomic<bool> started_{false};

 private:
  void Note(const std::string& what) {
    std::lock_guard lock(mutex_);
    events_.push_back(what);
  }
  std::mutex mutex_;
  std::vector<std::string> events_;
};

}  // namespace omniform::agents::test_objects
