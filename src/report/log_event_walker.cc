// WalkLogEvents (log_event_walker.h): the LCM log's event framing, checked
// before lcm::LogFile reads each event.
#include "omniform/report/log_event_walker.h"

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <system_error>
#include <vector>

namespace omniform::report {

namespace {

constexpr uint32_t kMagic = 0xEDA1DA01u;
constexpr int64_t kHeaderBytes = 4 + 8 + 8 + 4 + 4;  // magic, eventnum, timestamp, channellen, datalen
constexpr int32_t kMaxChannelLength = 999;           // LCM's reader asserts below 1000
constexpr size_t kMaxProblemsListed = 20;

uint32_t BigEndian32(const unsigned char* p) {
  return (static_cast<uint32_t>(p[0]) << 24) | (static_cast<uint32_t>(p[1]) << 16) |
         (static_cast<uint32_t>(p[2]) << 8) | static_cast<uint32_t>(p[3]);
}

int64_t BigEndian64(const unsigned char* p) {
  return static_cast<int64_t>((static_cast<uint64_t>(BigEndian32(p)) << 32) | BigEndian32(p + 4));
}

/// What the walk found at one offset.
struct HeaderCheck {
  enum Kind { kEvent, kNoMagic, kBadHeader, kTruncated, kEnd } kind = kEnd;
  int64_t eventnum = 0;
  int64_t event_bytes = 0;  // header + channel + data, for kEvent
  bool followed_by_event = true;  // EOF or a magic word right after it (kEvent)
  std::string reason;
};

/// Reads the event header at `offset` of `file` (size `size`) and its
/// channel name, then seeks back to `offset`.
HeaderCheck CheckHeader(FILE* file, int64_t offset, int64_t size) {
  HeaderCheck check;
  if (offset >= size) return check;
  unsigned char header[kHeaderBytes];
  const int64_t available = std::min<int64_t>(kHeaderBytes, size - offset);
  fseeko(file, offset, SEEK_SET);
  const size_t got = fread(header, 1, static_cast<size_t>(available), file);
  fseeko(file, offset, SEEK_SET);
  if (static_cast<int64_t>(got) < 4 || BigEndian32(header) != kMagic) {
    check.kind = static_cast<int64_t>(got) < 4 ? HeaderCheck::kTruncated : HeaderCheck::kNoMagic;
    check.reason = check.kind == HeaderCheck::kTruncated
                       ? std::to_string(size - offset) + " stray bytes at the end"
                       : "no event starts here";
    return check;
  }
  if (static_cast<int64_t>(got) < kHeaderBytes) {
    check.kind = HeaderCheck::kTruncated;
    check.reason = "the event header ends " + std::to_string(kHeaderBytes - static_cast<int64_t>(got)) +
                   " bytes early";
    return check;
  }
  check.eventnum = BigEndian64(header + 4);
  const auto channel_length = static_cast<int32_t>(BigEndian32(header + 20));
  const auto data_length = static_cast<int32_t>(BigEndian32(header + 24));
  if (channel_length < 1 || channel_length > kMaxChannelLength || data_length < 0) {
    check.kind = HeaderCheck::kBadHeader;
    check.reason = "channel length " + std::to_string(channel_length) + ", data length " +
                   std::to_string(data_length);
    return check;
  }
  check.event_bytes = kHeaderBytes + channel_length + data_length;
  if (offset + check.event_bytes > size) {
    check.kind = HeaderCheck::kTruncated;
    check.reason = "the event needs " + std::to_string(check.event_bytes) + " bytes, " +
                   std::to_string(size - offset) + " remain";
    return check;
  }
  std::string channel(static_cast<size_t>(channel_length), '\0');
  fseeko(file, offset + kHeaderBytes, SEEK_SET);
  const size_t channel_got = fread(channel.data(), 1, channel.size(), file);
  fseeko(file, offset, SEEK_SET);
  bool printable = channel_got == channel.size();
  for (const char c : channel) printable = printable && c > 0x20 && c < 0x7f;
  if (!printable) {
    check.kind = HeaderCheck::kBadHeader;
    check.reason = "the channel name is not printable";
    return check;
  }
  check.kind = HeaderCheck::kEvent;
  const int64_t next = offset + check.event_bytes;
  if (next + 4 <= size) {
    unsigned char magic[4];
    fseeko(file, next, SEEK_SET);
    check.followed_by_event = fread(magic, 1, 4, file) == 4 && BigEndian32(magic) == kMagic;
    fseeko(file, offset, SEEK_SET);
  } else {
    check.followed_by_event = next == size;
  }
  return check;
}

/// The offset of the next magic word after `offset`, or `size`.
int64_t NextMagic(FILE* file, int64_t offset, int64_t size) {
  fseeko(file, offset + 1, SEEK_SET);
  uint32_t window = 0;
  for (int64_t position = offset + 1; position < size; ++position) {
    const int c = fgetc(file);
    if (c == EOF) break;
    window = (window << 8) | static_cast<uint32_t>(c);
    if (window == kMagic && position - 3 > offset) return position - 3;
  }
  return size;
}

/// The event at `offset`, whose header CheckHeader accepted, read directly:
/// lcm::LogFile refuses an intact event when damage follows it.
bool ReadEventDirectly(FILE* file, int64_t offset, std::vector<uint8_t>* data, lcm::LogEvent* event) {
  unsigned char header[kHeaderBytes];
  fseeko(file, offset, SEEK_SET);
  if (fread(header, 1, sizeof(header), file) != sizeof(header)) return false;
  event->eventnum = BigEndian64(header + 4);
  event->timestamp = BigEndian64(header + 12);
  const auto channel_length = static_cast<size_t>(BigEndian32(header + 20));
  event->datalen = static_cast<int32_t>(BigEndian32(header + 24));
  event->channel.assign(channel_length, '\0');
  data->resize(static_cast<size_t>(event->datalen));
  if (fread(event->channel.data(), 1, channel_length, file) != channel_length) return false;
  if (fread(data->data(), 1, data->size(), file) != data->size()) return false;
  event->data = data->data();
  return true;
}

}  // namespace

LogWalkSummary WalkLogEvents(const std::string& path, const std::function<void(const lcm::LogEvent&)>& on_event) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw ReportInputError(path + ": " + (std::filesystem::exists(path, error) ? "not a regular file"
                                                                              : "no such file"));
  }
  const auto size = static_cast<int64_t>(std::filesystem::file_size(path, error));
  lcm::LogFile file(path, "r");
  if (error || !file.good()) throw ReportInputError(path + ": cannot be opened for reading");
  FILE* stream = file.getFilePtr();

  LogWalkSummary summary;
  int64_t problems_total = 0;
  const auto problem = [&](const std::string& text) {
    if (summary.problems.size() < kMaxProblemsListed) summary.problems.push_back(text);
    ++problems_total;
  };
  int64_t offset = 0;
  std::vector<uint8_t> direct_data;
  while (offset < size) {
    const HeaderCheck check = CheckHeader(stream, offset, size);
    const std::string where = "at byte " + std::to_string(offset) + " (after " +
                              std::to_string(summary.events_read) + " events)";
    if (check.kind == HeaderCheck::kTruncated) {
      problem("truncated " + where + ": " + check.reason);
      summary.bytes_skipped += size - offset;
      break;
    }
    if (check.kind == HeaderCheck::kNoMagic || check.kind == HeaderCheck::kBadHeader) {
      const int64_t next = NextMagic(stream, offset, size);
      problem("corrupt " + where + ": " + check.reason + "; skipped " + std::to_string(next - offset) +
              " bytes");
      summary.bytes_skipped += next - offset;
      offset = next;
      continue;
    }
    // The header is sane, so lcm::LogFile reads exactly this event.
    lcm::LogEvent direct_event;
    const lcm::LogEvent* event = nullptr;
    if (check.followed_by_event) {
      event = file.readNextEvent();
    } else if (ReadEventDirectly(stream, offset, &direct_data, &direct_event)) {
      event = &direct_event;
    }
    if (event == nullptr) {
      problem("unreadable " + where);
      summary.bytes_skipped += size - offset;
      break;
    }
    ++summary.events_read;
    on_event(*event);
    offset += check.event_bytes;
  }
  if (problems_total > static_cast<int64_t>(summary.problems.size())) {
    summary.problems.push_back("... and " +
                               std::to_string(problems_total - static_cast<int64_t>(summary.problems.size())) +
                               " more damaged stretches");
  }
  return summary;
}

}  // namespace omniform::report
