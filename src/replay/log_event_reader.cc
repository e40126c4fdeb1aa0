#include "omniform/replay/log_event_reader.h"

#include <filesystem>
#include <system_error>

namespace omniform::replay {

namespace {

constexpr uint32_t kMagic = 0xEDA1DA01u;
constexpr int64_t kHeaderBytes = 4 + 8 + 8 + 4 + 4;  // magic, eventnum, timestamp, channel length, data length
constexpr int32_t kMaxChannelLength = 999;           // lcm::LogFile asserts from 1000 on
constexpr size_t kMaxProblemsListed = 20;

uint32_t BigEndian32(const unsigned char* p) {
  return (static_cast<uint32_t>(p[0]) << 24) | (static_cast<uint32_t>(p[1]) << 16) |
         (static_cast<uint32_t>(p[2]) << 8) | static_cast<uint32_t>(p[3]);
}

int64_t BigEndian64(const unsigned char* p) {
  return static_cast<int64_t>((static_cast<uint64_t>(BigEndian32(p)) << 32) | BigEndian32(p + 4));
}

}  // namespace

LogEventReader::LogEventReader(const std::string& path) : path_(path) {
  std::error_code error;
  if (!std::filesystem::exists(path, error)) throw LogReadError(path + ": no such file");
  if (!std::filesystem::is_regular_file(path, error)) throw LogReadError(path + ": not a regular file");
  size_ = static_cast<int64_t>(std::filesystem::file_size(path, error));
  if (error) throw LogReadError(path + ": cannot read its size (" + error.message() + ")");
  file_ = std::fopen(path.c_str(), "rb");
  if (file_ == nullptr) throw LogReadError(path + ": cannot be opened for reading");
}

LogEventReader::~LogEventReader() {
  if (file_ != nullptr) std::fclose(file_);
}

void LogEventReader::Problem(const std::string& text) {
  if (problems_.size() < kMaxProblemsListed) {
    problems_.push_back(text);
  } else if (problems_.size() == kMaxProblemsListed) {
    problems_.push_back("... and more damaged stretches");
  }
  ++problems_total_;
}

LogEventReader::Header LogEventReader::CheckHeader(int64_t offset, int32_t* channel_length, int32_t* data_length,
                                                   std::string* reason) {
  if (offset >= size_) return Header::kEnd;
  unsigned char header[kHeaderBytes];
  const int64_t available = std::min<int64_t>(kHeaderBytes, size_ - offset);
  if (fseeko(file_, offset, SEEK_SET) != 0) {
    *reason = "cannot seek";
    return Header::kTruncated;
  }
  const auto got = static_cast<int64_t>(std::fread(header, 1, static_cast<size_t>(available), file_));
  if (got < 4) {
    *reason = std::to_string(size_ - offset) + " stray bytes at the end";
    return Header::kTruncated;
  }
  if (BigEndian32(header) != kMagic) {
    *reason = "no event starts here";
    return Header::kBad;
  }
  if (got < kHeaderBytes) {
    *reason = "the event header ends " + std::to_string(kHeaderBytes - got) + " bytes early";
    return Header::kTruncated;
  }
  *channel_length = static_cast<int32_t>(BigEndian32(header + 20));
  *data_length = static_cast<int32_t>(BigEndian32(header + 24));
  if (*channel_length < 1 || *channel_length > kMaxChannelLength || *data_length < 0) {
    *reason = "channel length " + std::to_string(*channel_length) + ", data length " + std::to_string(*data_length);
    return Header::kBad;
  }
  const int64_t event_bytes = kHeaderBytes + *channel_length + *data_length;
  if (offset + event_bytes > size_) {
    *reason = "the event needs " + std::to_string(event_bytes) + " bytes, " + std::to_string(size_ - offset) +
              " remain";
    return Header::kTruncated;
  }
  std::string channel(static_cast<size_t>(*channel_length), '\0');
  bool printable = std::fread(channel.data(), 1, channel.size(), file_) == channel.size();
  for (const char c : channel) printable = printable && c > 0x20 && c < 0x7f;
  if (!printable) {
    *reason = "the channel name is not printable";
    return Header::kBad;
  }
  return Header::kEvent;
}

int64_t LogEventReader::NextMagic(int64_t offset) {
  if (fseeko(file_, offset + 1, SEEK_SET) != 0) return size_;
  uint32_t window = 0;
  for (int64_t position = offset + 1; position < size_; ++position) {
    const int c = std::fgetc(file_);
    if (c == EOF) break;
    window = (window << 8) | static_cast<uint32_t>(c);
    if (window == kMagic && position - 3 > offset) return position - 3;
  }
  return size_;
}

bool LogEventReader::ReadBody(int64_t offset, int32_t channel_length, int32_t data_length, LogEvent* event) {
  unsigned char header[kHeaderBytes];
  if (fseeko(file_, offset, SEEK_SET) != 0 || std::fread(header, 1, sizeof(header), file_) != sizeof(header)) {
    return false;
  }
  event->offset = offset;
  event->eventnum = BigEndian64(header + 4);
  event->timestamp = BigEndian64(header + 12);
  event->channel.assign(static_cast<size_t>(channel_length), '\0');
  event->data.resize(static_cast<size_t>(data_length));
  return std::fread(event->channel.data(), 1, event->channel.size(), file_) == event->channel.size() &&
         std::fread(event->data.data(), 1, event->data.size(), file_) == event->data.size();
}

bool LogEventReader::Next(LogEvent* event) {
  while (!truncated_ && offset_ < size_) {
    int32_t channel_length = 0;
    int32_t data_length = 0;
    std::string reason;
    const Header header = CheckHeader(offset_, &channel_length, &data_length, &reason);
    const std::string where =
        "at byte " + std::to_string(offset_) + " (after " + std::to_string(events_read_) + " events)";
    if (header == Header::kEnd) break;
    if (header == Header::kTruncated) {
      Problem("truncated " + where + ": " + reason);
      bytes_skipped_ += size_ - offset_;
      truncated_ = true;
      break;
    }
    if (header == Header::kBad) {
      const int64_t next = NextMagic(offset_);
      Problem("corrupt " + where + ": " + reason + "; skipped " + std::to_string(next - offset_) + " bytes");
      bytes_skipped_ += next - offset_;
      offset_ = next;
      continue;
    }
    if (!ReadBody(offset_, channel_length, data_length, event)) {
      Problem("unreadable " + where);
      bytes_skipped_ += size_ - offset_;
      truncated_ = true;
      break;
    }
    offset_ += kHeaderBytes + channel_length + data_length;
    ++events_read_;
    return true;
  }
  return false;
}

bool LogEventReader::ReadAt(int64_t offset, LogEvent* event) {
  int32_t channel_length = 0;
  int32_t data_length = 0;
  std::string reason;
  if (offset < 0 || CheckHeader(offset, &channel_length, &data_length, &reason) != Header::kEvent) return false;
  return ReadBody(offset, channel_length, data_length, event);
}

}  // namespace omniform::replay
