#include "omniform/replay/log_event_reader.h"

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace omniform::replay {
namespace {

// Five events written by LCM's own writer: channel "C<k>", k + 1 bytes of value k.
std::string WriteLog(const std::string& name) {
  const std::string path = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(getpid()) + ".lcm");
  lcm::LogFile file(path, "w");  // closed when it goes, at the return
  for (int k = 0; k < 5; ++k) {
    std::vector<uint8_t> data(static_cast<size_t>(k + 1), static_cast<uint8_t>(k));
    lcm::LogEvent event;
    event.eventnum = k;
    event.timestamp = 1000 + k;
    event.channel = "C" + std::to_string(k);
    event.datalen = static_cast<int32_t>(data.size());
    event.data = data.data();
    file.writeEvent(&event);
  }
  return path;
}

std::vector<char> Bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void Write(const std::string& path, const std::vector<char>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Header 28 bytes + channel (2) + data (k + 1): event k starts at 31k + k(k−1)/2... computed by walking.
std::vector<int64_t> Offsets(const std::string& path) {
  LogEventReader reader(path);
  std::vector<int64_t> offsets;
  LogEvent event;
  while (reader.Next(&event)) offsets.push_back(event.offset);
  return offsets;
}

TEST(LogEventReader, ReadsEveryEventInOrder) {
  const std::string path = WriteLog("reader_whole");
  LogEventReader reader(path);
  LogEvent event;
  for (int k = 0; k < 5; ++k) {
    ASSERT_TRUE(reader.Next(&event)) << k;
    EXPECT_EQ(event.channel, "C" + std::to_string(k));
    EXPECT_EQ(event.timestamp, 1000 + k);
    EXPECT_EQ(event.data, std::vector<uint8_t>(static_cast<size_t>(k + 1), static_cast<uint8_t>(k)));
  }
  EXPECT_FALSE(reader.Next(&event));
  EXPECT_TRUE(reader.problems().empty());
  EXPECT_FALSE(reader.truncated());
  EXPECT_EQ(reader.events_read(), 5);
  std::remove(path.c_str());
}

TEST(LogEventReader, ReadAtGivesTheSameEventAgain) {
  const std::string path = WriteLog("reader_at");
  const std::vector<int64_t> offsets = Offsets(path);
  ASSERT_EQ(offsets.size(), 5u);
  LogEventReader reader(path);
  LogEvent event;
  ASSERT_TRUE(reader.ReadAt(offsets[3], &event));
  EXPECT_EQ(event.channel, "C3");
  EXPECT_EQ(event.data.size(), 4u);
  EXPECT_FALSE(reader.ReadAt(offsets[3] + 1, &event));  // not an event's start
  std::remove(path.c_str());
}

TEST(LogEventReader, TruncatedLogGivesTheWholeEventsAndSaysWhere) {
  const std::string path = WriteLog("reader_truncated");
  const std::vector<int64_t> offsets = Offsets(path);
  std::vector<char> bytes = Bytes(path);
  bytes.resize(static_cast<size_t>(offsets[3] + 30));  // into event 3's channel/data
  Write(path, bytes);
  LogEventReader reader(path);
  LogEvent event;
  int events = 0;
  while (reader.Next(&event)) ++events;
  EXPECT_EQ(events, 3);
  EXPECT_TRUE(reader.truncated());
  ASSERT_EQ(reader.problems().size(), 1u);
  EXPECT_NE(reader.problems()[0].find("truncated at byte " + std::to_string(offsets[3])), std::string::npos)
      << reader.problems()[0];
  EXPECT_EQ(reader.bytes_skipped(), 30);
  std::remove(path.c_str());
}

TEST(LogEventReader, ChannelLengthThatMakesLcmAssertIsSkippedAndTheWalkResynchronises) {
  const std::string path = WriteLog("reader_corrupt");
  const std::vector<int64_t> offsets = Offsets(path);
  std::vector<char> bytes = Bytes(path);
  // Event 1's channel length := 5000 (lcm::LogFile asserts on ≥ 1000).
  const size_t at = static_cast<size_t>(offsets[1] + 20);
  bytes[at] = 0;
  bytes[at + 1] = 0;
  bytes[at + 2] = static_cast<char>(5000 >> 8);
  bytes[at + 3] = static_cast<char>(5000 & 0xff);
  Write(path, bytes);
  LogEventReader reader(path);
  LogEvent event;
  std::vector<std::string> channels;
  while (reader.Next(&event)) channels.push_back(event.channel);
  EXPECT_EQ(channels, (std::vector<std::string>{"C0", "C2", "C3", "C4"}));
  ASSERT_EQ(reader.problems().size(), 1u);
  EXPECT_NE(reader.problems()[0].find("channel length 5000"), std::string::npos) << reader.problems()[0];
  EXPECT_FALSE(reader.truncated());
  std::remove(path.c_str());
}

TEST(LogEventReader, MissingFileThrowsNamingIt) {
  try {
    LogEventReader reader("/nonexistent/run.lcm");
    FAIL() << "no throw";
  } catch (const LogReadError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/run.lcm: no such file");
  }
}

}  // namespace
}  // namespace omniform::replay
