// LogRecorder: writes every message on the bus to an LCM log file, in the
// standard format that lcm-logplayer and formation_replay read (`--log FILE`).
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
// queued in the mailbox (it finishes the few frames in encoding): a process
// ending stops its producers, then Drain()s the recorder (the queue can hold
// seconds of camera frames when the disk is slower than the run), then
// stops it.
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
//
// Camera frames (R<i>.IMAGE, frame_t) are written as published, or — with
// LogFrames::kJpeg (formation_sim --log-frames jpeg) — JPEG-encoded at
// LogRecorderParams::jpeg_quality (default kLogJpegQuality = 90, the quality
// of the bus's own JPEG frames over udpm://): a 640 x 480 YUYV frame of
// 614 KB becomes about 70 KB (DESIGN.md "Logs and replay"). A frame already
// JPEG, an empty one (a frame the link dropped) and bytes that do not decode
// as a frame_t are written as received. Encoding never runs on a publisher's
// thread (the simulator's control loop waits for nothing of the log): the
// recorder's thread hands each frame to one of `encoder_threads` encoding
// tasks (about 3 ms a frame; a lockstep run makes frames faster than one
// core encodes them) and writes every message in the order it came, a frame
// once its encoding is done. At most kMaxFramesInHand frames wait for or
// are in encoding; a frame that comes while that many are is written raw,
// as received, and counted (frames_written_raw()): the log stays whole and
// in order, and memory bounded, when the machine cannot keep up, rather
// than the queue filling and dropping messages of every kind. A lockstep
// run need not go faster than its log is encoded: its frame producer calls
// AwaitEncoderRoom() before each frame (formation_sim does), which returns
// at once unless half of kMaxFramesInHand are in hand — the run then waits
// for the encoders, no longer than needed, and no frame is written raw.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "omniform/agents/live_object.h"

namespace omniform::agents {

/// How the recorder writes camera frames (R<i>.IMAGE).
enum class LogFrames {
  kAsPublished,  ///< the bytes as they travelled on the bus
  kJpeg,         ///< YUYV and BGR frames JPEG-encoded (FORMAT_JPEG) on the recorder's thread
};

/// [1, 100] libjpeg quality of LogFrames::kJpeg by default: the bus's own
/// (formation_sim --frames jpeg) and the bridge's default video.jpeg_quality.
inline constexpr int kLogJpegQuality = 90;

struct LogRecorderParams {
  std::string channels = ".*";  ///< the channels written (an LCM channel regex, matched whole)
  LogFrames frames = LogFrames::kAsPublished;
  int jpeg_quality = kLogJpegQuality;  ///< [1, 100], for LogFrames::kJpeg
  int encoder_threads = 2;             ///< [1, 16]: frames encoded at once, for LogFrames::kJpeg
};

class LogRecorder final : public LiveObject {
 public:
  static constexpr size_t kMaxQueued = 4096;
  /// LogFrames::kJpeg: frames in encoding or waiting for it, at most (16
  /// raw 640 x 480 frames are 10 MB).
  static constexpr size_t kMaxFramesInHand = 16;

  /// Opens `path` for writing; throws BusError naming it if that fails, and
  /// std::invalid_argument for a jpeg_quality outside [1, 100] or
  /// encoder_threads outside [1, 16].
  /// `clock` runs the recorder's once-a-second flush (a wall clock keeps
  /// flushing while simulated time stands still); it does not stamp events.
  LogRecorder(Bus& bus, Clock& clock, const std::string& path, const LogRecorderParams& params);
  LogRecorder(Bus& bus, Clock& clock, const std::string& path, const std::string& channels = ".*");
  ~LogRecorder() override;

  uint64_t written() const { return written_.load(); }
  /// Frames written JPEG-encoded by this recorder (LogFrames::kJpeg).
  uint64_t frames_encoded() const { return frames_encoded_.load(); }
  /// LogFrames::kJpeg: frames written raw because kMaxFramesInHand were in hand.
  uint64_t frames_written_raw() const { return frames_written_raw_.load(); }
  /// LogFrames::kJpeg: waits, for at most `timeout_s` of wall time, while
  /// kMaxFramesInHand / 2 frames or more are in hand or still in the mailbox
  /// (see the top); false if
  /// that did not change in time. Thread-safe; returns at once otherwise.
  bool AwaitEncoderRoom(double timeout_s = 1.0);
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
  using Bytes = std::shared_ptr<const std::vector<uint8_t>>;
  /// One frame's encoding: the task fills `jpeg` (null: write the frame as
  /// received), then sets `done`, then wakes the recorder's thread.
  struct EncodeJob {
    Bytes jpeg;
    std::atomic<bool> done{false};
  };
  /// A message taken from the mailbox, not written yet (recorder thread only).
  struct Pending {
    RawMessage message;
    bool encode = false;  // a frame for the encoders
    std::shared_ptr<EncodeJob> job;  // set once its encoding task started
    std::future<void> task;          // that task (joined before the frame is written)
  };

  void Take(const RawMessage& message);
  /// Starts encodings while fewer than encoder_threads run, and writes the
  /// messages at the head that are ready; with `wait`, all of them.
  void Pump(bool wait);
  void Write(const RawMessage& message, const Bytes& bytes);
  void ShareFramesInHand();
  void OnStop() override;

  std::string path_;
  LogRecorderParams params_;
  std::unique_ptr<lcm::LogFile> log_;
  Bus::SubscriptionId subscription_ = 0;
  std::atomic<uint64_t> written_{0};
  std::atomic<uint64_t> write_errors_{0};
  std::atomic<uint64_t> frames_encoded_{0};
  std::atomic<uint64_t> frames_written_raw_{0};
  int64_t last_timestamp_ = 0;  // recorder thread only
  std::deque<Pending> pending_;  // recorder thread only, in the order taken
  size_t frames_in_hand_ = 0;    // of pending_, those with `encode`
  // frames_in_hand_ for AwaitEncoderRoom, notified as it falls.
  std::mutex room_mutex_;
  std::condition_variable room_changed_;
  size_t frames_in_hand_shared_ = 0;  // guarded by room_mutex_
  int running_encoders_ = 0;     // of those, launched and not written
};

}  // namespace omniform::agents
