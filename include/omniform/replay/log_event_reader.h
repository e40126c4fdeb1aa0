#pragma once
// LogEventReader: the events of an LCM log file (the standard format of
// `lcm-logger`, written by agents::LogRecorder for `--log`), read one at a
// time and in file order, without ever trusting the file.
//
// LCM 1.3.1's lcm::LogFile asserts on a channel length ≥ 1000 and allocates
// whatever a corrupt data length says, so a damaged log would abort the
// process. This reader walks the event framing itself (the same rules as
// report::ReadRunLog, src/report/run_log.cc, whose walker is private to the
// report): an event is taken when its header is sane — the magic word
// 0xEDA1DA01, a channel length of 1..999 printable characters, a data length
// ≥ 0 that fits in the file. After a damaged stretch the walk resynchronises
// on the next magic word; an event that runs past the end of the file ends
// the walk (a truncated log). What was skipped is described in problems(),
// never thrown.
//
// Big events (camera frames) need not be kept: each event carries its byte
// offset, and ReadAt() reads it again later.
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

namespace omniform::replay {

/// The file cannot be opened or is not a regular file; the message names it.
class LogReadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One event of the log.
struct LogEvent {
  int64_t offset = 0;     ///< byte offset of the event's header in the file
  int64_t eventnum = 0;   ///< the writer's event number
  int64_t timestamp = 0;  ///< µs, the run's clock when the writer got it (log_recorder.h)
  std::string channel;
  std::vector<uint8_t> data;
};

class LogEventReader {
 public:
  /// Opens `path`. Throws LogReadError naming it when it is missing, not a
  /// regular file or cannot be read.
  explicit LogEventReader(const std::string& path);
  ~LogEventReader();
  LogEventReader(const LogEventReader&) = delete;
  LogEventReader& operator=(const LogEventReader&) = delete;

  /// The next well-framed event into `*event`; false at the end of the file
  /// or where a truncated event ends what can be read.
  bool Next(LogEvent* event);
  /// The event whose header is at `offset` (an offset Next() gave), read
  /// again; false if it cannot be read.
  bool ReadAt(int64_t offset, LogEvent* event);

  const std::string& path() const { return path_; }
  int64_t size() const { return size_; }
  /// Damage found so far, e.g. "truncated at byte 1234 (after 17 events): the
  /// event needs 614483 bytes, 2000 remain"; empty for a whole log.
  const std::vector<std::string>& problems() const { return problems_; }
  /// Bytes in damaged stretches (skipped, or cut off at the end).
  int64_t bytes_skipped() const { return bytes_skipped_; }
  /// The walk stopped at an event cut off by the end of the file.
  bool truncated() const { return truncated_; }
  int64_t events_read() const { return events_read_; }

 private:
  enum class Header { kEvent, kBad, kTruncated, kEnd };
  Header CheckHeader(int64_t offset, int32_t* channel_length, int32_t* data_length, std::string* reason);
  int64_t NextMagic(int64_t offset);
  bool ReadBody(int64_t offset, int32_t channel_length, int32_t data_length, LogEvent* event);
  void Problem(const std::string& text);

  std::string path_;
  std::FILE* file_ = nullptr;
  int64_t size_ = 0;
  int64_t offset_ = 0;  // of the next event to look at
  std::vector<std::string> problems_;
  int64_t problems_total_ = 0;
  int64_t bytes_skipped_ = 0;
  bool truncated_ = false;
  int64_t events_read_ = 0;
};

}  // namespace omniform::replay
