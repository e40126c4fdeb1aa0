// LogRecorder: writes every message on the bus to an LCM log file, in the
// standard format that lcm-logplayer and lcm-spy read (`--log FILE`).
//
// @system LogRecorder
// @input  every channel (raw bytes, as received)
// @output FILE (lcm::LogFile)
// @endsystem
//
// Writing happens on the recorder's own thread, off the dispatch thread and
// off every agent's. Its mailbox holds at most kMaxQueued messages: beyond
// that the oldest are dropped and counted (dropped()), never silently. The
// file is flushed every second and closed on Stop(), which is where a
// SIGINT'd process ends up too. Stop() writes nothing more of what is still
// queued: a process ending stops its producers, then Drain()s the recorder
// (the queue can hold seconds of camera frames when the disk is slower than
// the run), then stops it.
//
// Event times (the timestamp lcm-logplayer paces a replay by) are the run's
// clock (DESIGN.md "Time") when the Bus delivered the message
// (RawMessage::run_utime), in microseconds: simulated time when the Bus
// drives a SimulatedClock — formation_sim, lockstep or real-time, and
// formation_node --clock sim — so that a log of a lockstep run that took 2 s
// for 54 s simulated spans 54 s and plays back at the run's own pace; wall
// time (Unix epoch) otherwise. They never decrease in a log: a message handed
// over out of order (two publishing threads, a wall clock stepped back) is
// written with the latest time written before it.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "omniform/agents/live_object.h"

namespace omniform::agents {

class LogRecorder final : public LiveObject {
 public:
  static constexpr size_t kMaxQueued = 4096;

  /// Opens `path` for writing; throws BusError naming it if that fails.
  /// `clock` runs the recorder's once-a-second flush (a wall clock keeps
  /// flushing while simulated time stands still); it does not stamp events.
  LogRecorder(Bus& bus, Clock& clock, const std::string& path, const std::string& channels = ".*");
  ~LogRecorder() override;

  uint64_t written() const { return written_.load(); }
  uint64_t write_errors() const { return write_errors_.load(); }
  /// Messages the bus dropped for this recorder because it fell behind.
  uint64_t dropped() const;
  const std::string& path() const { return path_; }
  /// Waits until every message published before the call is written (over
  /// LCM, after 100 ms for the dispatch thread to hand them over), for at
  /// most `timeout_s` of wall time; false if that was not enough (or the
  /// recorder is not running).
  bool Drain(double timeout_s = 60.0);

 private:
  void Write(const RawMessage& message);
  void OnStop() override;

  std::string path_;
  std::unique_ptr<lcm::LogFile> log_;
  Bus::SubscriptionId subscription_ = 0;
  std::atomic<uint64_t> written_{0};
  std::atomic<uint64_t> write_errors_{0};
  int64_t last_timestamp_ = 0;  // recorder thread only
};

}  // namespace omniform::agents
