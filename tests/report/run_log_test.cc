// ReadRunLog: whole, truncated and corrupt logs, malformed payloads, bad files.
#include "omniform/report/run_log.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "report_test_util.h"

namespace omniform::report {
namespace {

using ::testing::HasSubstr;
using testing::TempPath;

// Bytes of one event: magic, eventnum, timestamp, channel length, data length, channel, data.
constexpr int64_t kEventHeader = 28;

int64_t WriteClockLog(const std::string& path, int events) {
  testing::TestLogWriter log(path);
  omniform_msgs::sim_clock_t clock{};
  for (int k = 0; k < events; ++k) {
    clock.utime = k * 50000;
    clock.tick = k;
    log.Add(messages::kSimClockChannel, clock);
  }
  log.Close();
  return kEventHeader + static_cast<int64_t>(std::string(messages::kSimClockChannel).size()) + clock.getEncodedSize();
}

void Overwrite(const std::string& path, int64_t offset, const std::vector<uint8_t>& bytes) {
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  file.seekp(offset);
  file.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

TEST(RunLog, ReadsEveryChannelOfAWholeLog) {
  const std::string path = TempPath("whole.lcm");
  testing::WriteCircleRun(path);
  const RunLog log = ReadRunLog(path);
  // 400 ticks of 50 ms; two robots.
  EXPECT_EQ(log.clocks.size(), 400u);
  EXPECT_EQ(log.truths.size(), 800u);
  EXPECT_EQ(log.commands.size(), 800u);
  EXPECT_EQ(log.frames.size(), 800u);
  EXPECT_EQ(log.detections.size(), 400u);
  EXPECT_EQ(log.estimates.size(), 400u);
  EXPECT_EQ(log.team_poses.size(), 400u);
  EXPECT_EQ(log.formations.size(), 1u);
  EXPECT_FALSE(log.modes.empty());
  EXPECT_EQ(log.events_ignored, 0);
  EXPECT_TRUE(log.Complete());
  std::filesystem::remove(path);
}

TEST(RunLog, TruncatedLogKeepsEveryWholeEvent) {
  const std::string path = TempPath("truncated.lcm");
  const int64_t event_bytes = WriteClockLog(path, 50);
  std::filesystem::resize_file(path, static_cast<uintmax_t>(50 * event_bytes - 10));
  const RunLog log = ReadRunLog(path);
  EXPECT_EQ(log.events_read, 49);
  EXPECT_EQ(log.clocks.size(), 49u);
  ASSERT_EQ(log.problems.size(), 1u);
  EXPECT_THAT(log.problems[0], HasSubstr("truncated at byte " + std::to_string(49 * event_bytes)));
  EXPECT_FALSE(log.Complete());
  // A cut inside the header of the last event is also a truncation.
  std::filesystem::resize_file(path, static_cast<uintmax_t>(49 * event_bytes + 12));
  EXPECT_THAT(ReadRunLog(path).problems.at(0), HasSubstr("header ends"));
  std::filesystem::remove(path);
}

TEST(RunLog, CorruptHeaderIsSkippedAndReadingResumesAtTheNextEvent) {
  const std::string path = TempPath("corrupt.lcm");
  const int64_t event_bytes = WriteClockLog(path, 50);
  // Event 10's channel length becomes 0x7fffffff: LCM 1.3.1's own reader would
  // assert; event 20's data length becomes negative; event 30's magic is gone.
  Overwrite(path, 10 * event_bytes + 20, {0x7f, 0xff, 0xff, 0xff});
  Overwrite(path, 20 * event_bytes + 24, {0xff, 0xff, 0xff, 0xf0});
  Overwrite(path, 30 * event_bytes, {0, 0, 0, 0});
  const RunLog log = ReadRunLog(path);
  EXPECT_EQ(log.events_read, 47);
  ASSERT_EQ(log.problems.size(), 3u);
  EXPECT_THAT(log.problems[0], HasSubstr("corrupt at byte " + std::to_string(10 * event_bytes)));
  EXPECT_THAT(log.problems[0], HasSubstr("channel length 2147483647"));
  EXPECT_THAT(log.problems[1], HasSubstr("data length -16"));
  EXPECT_THAT(log.problems[2], HasSubstr("no event starts here"));
  EXPECT_EQ(log.bytes_skipped, 3 * event_bytes);
  EXPECT_EQ(log.clocks.back().tick, 49);
  std::filesystem::remove(path);
}

TEST(RunLog, MalformedPayloadsAreRejectedAndCountedPerChannel) {
  const std::string path = TempPath("malformed.lcm");
  testing::TestLogWriter writer(path);
  omniform_msgs::pose_truth_t truth{};
  truth.robot = 1;
  writer.Add("R1.POSE_TRUTH", truth);
  writer.AddRaw("R1.POSE_TRUTH", {1, 2, 3, 4, 5, 6, 7, 8, 9});  // not a pose_truth_t
  truth.robot = 3;
  writer.Add("R1.POSE_TRUTH", truth);  // robot 3's truth on robot 1's channel
  writer.AddRaw("R1.HEARTBEAT", {0});  // a channel the report does not read
  writer.Close();
  const RunLog log = ReadRunLog(path);
  EXPECT_EQ(log.truths.size(), 1u);
  EXPECT_EQ(log.rejected_by_channel.at("R1.POSE_TRUTH"), 2);
  EXPECT_EQ(log.events_ignored, 1);
  EXPECT_TRUE(log.problems.empty());
  EXPECT_FALSE(log.Complete());
  std::filesystem::remove(path);
}

TEST(RunLog, MissingEmptyOrForeignFileThrowsNamingIt) {
  const std::string missing = TempPath("does_not_exist.lcm");
  EXPECT_THAT([&] { ReadRunLog(missing); },
              ::testing::ThrowsMessage<ReportInputError>(HasSubstr(missing + ": no such file")));
  const std::string empty = TempPath("empty.lcm");
  std::ofstream(empty).close();
  EXPECT_THAT([&] { ReadRunLog(empty); },
              ::testing::ThrowsMessage<ReportInputError>(HasSubstr(empty + ": not an LCM log")));
  const std::string text = TempPath("text.lcm");
  std::ofstream(text) << "%YAML:1.0\nname: not a log\n";
  EXPECT_THAT([&] { ReadRunLog(text); }, ::testing::ThrowsMessage<ReportInputError>(HasSubstr("not an LCM log")));
  EXPECT_THAT([&] { ReadRunLog("/tmp"); }, ::testing::ThrowsMessage<ReportInputError>(HasSubstr("not a regular file")));
  std::filesystem::remove(empty);
  std::filesystem::remove(text);
}

}  // namespace
}  // namespace omniform::report
