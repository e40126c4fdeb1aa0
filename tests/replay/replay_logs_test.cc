// formation_replay (and formation_report) on the logs a run writes and on
// damaged copies of them, end to end with the built tools (DESIGN.md "Logs
// and replay"): JPEG-framed logs (--log-frames jpeg), frames and detections
// whose array lengths are damaged, undecodable JPEG, garbage between events,
// and the event times of every log. The logs are written by the test, a few
// seconds of the paper scenario each, in a temporary directory (/dev/shm
// when there is one) removed at the end.
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <opencv2/core/persistence.hpp>
#include <opencv2/videoio.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "omniform/messages/guarded_decode.h"
#include "omniform/messages/messages.h"
#include "tools/tool_runner.h"

namespace {

namespace fs = std::filesystem;
using omniform::testing::RunTool;
using omniform::testing::ToolResult;

const std::string kBinary = OMNIFORM_BINARY_DIR;
const std::string kSource = OMNIFORM_SOURCE_DIR;
const std::string kConfig = kSource + "/configs/paper_switching.yaml";
// Generous (a sanitizer build is slow); the assertions on time are relative.
constexpr double kToolTimeoutS = 900;

struct ToolRun {
  ToolResult result;
  std::string out;  // stdout and stderr, in order
  double wall_s = 0;
};

/// Runs `args` with stdout joined to stderr, timed.
ToolRun RunCaptured(const std::vector<std::string>& args) {
  std::string command = "exec";
  for (const std::string& a : args) command += " '" + a + "'";
  command += " 1>&2";
  const auto start = std::chrono::steady_clock::now();
  ToolRun run;
  run.result = RunTool({"/bin/bash", "-c", command}, -1, 0, kToolTimeoutS);
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.out = run.result.stderr_text;
  return run;
}

ToolRun Replay(const std::string& log) { return RunCaptured({kBinary + "/formation_replay", log}); }

/// Rewrites `in` into `out` through `edit(channel, data)`, which may change
/// the event's bytes; returns how many events it changed.
template <typename Edit>
int Rewrite(const std::string& in, const std::string& out, Edit edit) {
  lcm::LogFile reader(in, "r");
  lcm::LogFile writer(out, "w");
  EXPECT_TRUE(reader.good() && writer.good());
  int changed = 0;
  while (const lcm::LogEvent* event = reader.readNextEvent()) {
    lcm::LogEvent copy = *event;
    std::vector<uint8_t> data(static_cast<const uint8_t*>(event->data),
                              static_cast<const uint8_t*>(event->data) + event->datalen);
    if (edit(event->channel, &data)) ++changed;
    copy.data = data.data();
    copy.datalen = static_cast<int32_t>(data.size());
    EXPECT_EQ(writer.writeEvent(&copy), 0);
  }
  return changed;
}

omniform_msgs::frame_t Frame(const std::vector<uint8_t>& data) {
  omniform_msgs::frame_t frame;
  EXPECT_EQ(omniform::messages::DecodeStatus::kOk,
            omniform::messages::GuardedDecode(data.data(), data.size(), &frame));
  return frame;
}

std::vector<uint8_t> Encoded(const omniform_msgs::frame_t& frame) {
  std::vector<uint8_t> bytes(static_cast<size_t>(frame.getEncodedSize()));
  frame.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

// Byte offsets in the encoded messages (after the 8-byte type hash), from
// src/messages/*.lcm: frame_t's `size` (utime, robot, tick, camera_id,
// width, height, format before it) and detections_t's `num_detections`
// (utime, robot, tick, frame_rejected).
constexpr size_t kFrameSizeAt = 8 + 8 + 4 + 8 + 4 + 4 + 4 + 1;
constexpr size_t kNumDetectionsAt = 8 + 8 + 4 + 8 + 1;

class ReplayLogs : public ::testing::Test {
 protected:
  // The same lockstep run (seed and all) logged three ways, and a run whose
  // robots see JPEG frames (--frames jpeg, as over udpm://).
  static void SetUpTestSuite() {
    char pattern[] = "/dev/shm/omniform_replay_logs_XXXXXX";
    char fallback[] = "/tmp/omniform_replay_logs_XXXXXX";
    const char* made = fs::is_directory("/dev/shm") ? mkdtemp(pattern) : nullptr;
    dir_ = made != nullptr ? made : mkdtemp(fallback);
    for (const char* frames : {"raw", "jpeg"}) {
      const std::string log = dir_ + "/" + frames + ".lcm";
      sims_[frames] = RunCaptured({kBinary + "/formation_sim", "--inproc", kConfig, "--duration", "3", "--quiet",
                                   "--log", log, "--log-frames", frames});
    }
    sims_["jpeg_bus"] = RunCaptured({kBinary + "/formation_sim", "--inproc", kConfig, "--duration", "2", "--quiet",
                                     "--frames", "jpeg", "--log", dir_ + "/jpeg_bus.lcm", "--log-frames", "jpeg"});
    // A run paced by the wall clock (--realtime): the simulator does not wait
    // for the robots' commands, so what it logs depends on the threads' timing.
    sims_["realtime"] = RunCaptured({kBinary + "/formation_sim", "--inproc", kConfig, "--duration", "2", "--quiet",
                                     "--realtime", "--log", dir_ + "/realtime.lcm", "--log-frames", "raw"});
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  void SetUp() override {
    for (const auto& [name, run] : sims_) ASSERT_EQ(run.result.exit_code, 0) << name << ": " << run.out;
  }

  static std::string Log(const std::string& name) { return dir_ + "/" + name + ".lcm"; }

  static std::string dir_;
  static std::map<std::string, ToolRun> sims_;
};

std::string ReplayLogs::dir_;
std::map<std::string, ToolRun> ReplayLogs::sims_;

// --log-frames jpeg: the log of the same run is a fraction of the raw one
// (frames are 614 KB raw, about 70 KB as JPEG at quality 90: 8.6x measured;
// the other messages are a few hundred bytes a tick), no frame went raw,
// and the report (with its video) and the replay both run on it. The
// robots saw raw frames, so the replay says it is not comparable bit for
// bit, and passes when every tick was answered.
TEST_F(ReplayLogs, AJpegFramedLogIsSmallAndReplaysAndReports) {
  const auto raw_bytes = static_cast<double>(fs::file_size(Log("raw")));
  const auto jpeg_bytes = static_cast<double>(fs::file_size(Log("jpeg")));
  std::printf("3 s log: raw frames %.1f MB, JPEG frames %.1f MB (%.1fx)\n", raw_bytes * 1e-6, jpeg_bytes * 1e-6,
              raw_bytes / jpeg_bytes);
  EXPECT_GE(raw_bytes / jpeg_bytes, 5.0);
  int frames = 0;
  {
    lcm::LogFile log(Log("jpeg"), "r");
    while (const lcm::LogEvent* event = log.readNextEvent()) {
      if (std::string(event->channel).find(".IMAGE") == std::string::npos) continue;
      const auto* data = static_cast<const uint8_t*>(event->data);
      const omniform_msgs::frame_t frame = Frame(std::vector<uint8_t>(data, data + event->datalen));
      if (frame.size == 0) continue;  // dropped by the simulated link
      EXPECT_TRUE(frame.format == omniform_msgs::frame_t::FORMAT_JPEG) << "tick " << frame.tick;
      ++frames;
    }
  }
  EXPECT_GT(frames, 150);  // 180 rendered, a few dropped by the link

  const ToolRun replay = Replay(Log("jpeg"));
  EXPECT_EQ(replay.result.exit_code, 0) << replay.out;
  EXPECT_NE(replay.out.find("not comparable: frames logged lossy (JPEG)"), std::string::npos) << replay.out;
  EXPECT_NE(replay.out.find("every tick was answered"), std::string::npos) << replay.out;
  EXPECT_EQ(replay.out.find("did not answer"), std::string::npos) << replay.out;

  const std::string video = dir_ + "/jpeg.avi";
  const std::string json = dir_ + "/jpeg_metrics.json";
  const ToolRun report = RunCaptured({kBinary + "/formation_report", Log("jpeg"), "--json", json, "--video", video});
  EXPECT_EQ(report.result.exit_code, 0) << report.out;
  cv::VideoCapture capture(video);
  ASSERT_TRUE(capture.isOpened());
  EXPECT_GE(capture.get(cv::CAP_PROP_FRAME_COUNT), 30.0);
  // The report's metrics do not depend on how the frames were logged.
  const std::string raw_json = dir_ + "/raw_metrics.json";
  ASSERT_EQ(RunCaptured({kBinary + "/formation_report", Log("raw"), "--json", raw_json}).result.exit_code, 0);
  cv::FileStorage a(json, cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  cv::FileStorage b(raw_json, cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  ASSERT_TRUE(a.isOpened() && b.isOpened());
  EXPECT_EQ(static_cast<int>(a["frames"]["rendered"]), static_cast<int>(b["frames"]["rendered"]));
  EXPECT_EQ(static_cast<int>(a["frames"]["rejected"]), static_cast<int>(b["frames"]["rejected"]));
}

// Frames the robots saw as JPEG (--frames jpeg) are logged as they were,
// not encoded again: that log replays bit for bit.
TEST_F(ReplayLogs, TheJpegFramesOfAJpegRunReplayBitIdentically) {
  const ToolRun replay = Replay(Log("jpeg_bus"));
  EXPECT_EQ(replay.result.exit_code, 0) << replay.out;
  EXPECT_NE(replay.out.find("identical: every output of every replayed tick is bit for bit the logged one"),
            std::string::npos)
      << replay.out;
}

// A realtime run's log goes through the replay: every tick is replayed and
// answered, and the replay says that such a run need not be bit-identical
// (its agents answered on the wall clock: on a fast machine it is, under a
// sanitizer's slowdown the estimators took frames at other times).
TEST_F(ReplayLogs, ARealtimeLogIsReplayedAndSaidToBeNoLockstepRun) {
  const ToolRun replay = Replay(Log("realtime"));
  EXPECT_TRUE(replay.result.exit_code == 0 || replay.result.exit_code == 1) << replay.out;
  EXPECT_NE(replay.out.find("the run was realtime, not lockstep"), std::string::npos) << replay.out;
  EXPECT_NE(replay.out.find("R1, R2, R3: 41 ticks"), std::string::npos) << replay.out;
  EXPECT_EQ(replay.out.find("did not answer"), std::string::npos) << replay.out;
  EXPECT_EQ(replay.out.find("do not decode"), std::string::npos) << replay.out;
}

// A log whose frame and detection messages are damaged in their array
// lengths (the guarded decoder refuses them): R1's DETECTIONS of three
// ticks, which R2's and R3's observers wait for, and R3's frame of tick 20.
// The replay ends in about the time of the clean one — no wall-clock
// timeout per tick nobody can answer — with exit 1, naming the damage and
// what differs. The clean log holds a mode switch and replays identically.
TEST_F(ReplayLogs, DamagedArrayLengthsCostSimulatedTimeOnly) {
  int switches = 0;
  {
    lcm::LogFile log(Log("raw"), "r");
    while (const lcm::LogEvent* event = log.readNextEvent()) {
      omniform_msgs::mode_t mode;
      if (std::string(event->channel).find(".MODE") != std::string::npos &&
          omniform::messages::GuardedDecode(event->data, static_cast<size_t>(event->datalen), &mode) ==
              omniform::messages::DecodeStatus::kOk &&
          !mode.previous.empty()) {
        ++switches;
      }
    }
  }
  EXPECT_GE(switches, 1) << "the 3 s run has a mode switch";
  const std::string damaged = dir_ + "/damaged_lengths.lcm";
  const int changed = Rewrite(Log("raw"), damaged, [](const std::string& channel, std::vector<uint8_t>* data) {
    if (channel == "R1.DETECTIONS") {
      omniform_msgs::detections_t detections;
      if (omniform::messages::GuardedDecode(data->data(), data->size(), &detections) !=
          omniform::messages::DecodeStatus::kOk) {
        return false;
      }
      if (detections.tick != 10 && detections.tick != 13 && detections.tick != 16) return false;
      (*data)[kNumDetectionsAt] = 0x7f;  // num_detections 32767 and more: past the end
      (*data)[kNumDetectionsAt + 1] = 0xff;
      return true;
    }
    if (channel == "R3.IMAGE" && Frame(*data).tick == 20) {
      for (size_t k = 0; k < 4; ++k) (*data)[kFrameSizeAt + k] = k == 0 ? 0x7f : 0xff;
      return true;
    }
    return false;
  });
  ASSERT_EQ(changed, 4);
  const ToolRun clean = Replay(Log("raw"));
  ASSERT_EQ(clean.result.exit_code, 0) << clean.out;
  EXPECT_NE(clean.out.find("identical: every output"), std::string::npos) << clean.out;
  const ToolRun replay = Replay(damaged);
  std::printf("replay: clean log %.2f s, damaged array lengths %.2f s of wall time\n", clean.wall_s, replay.wall_s);
  EXPECT_EQ(replay.result.exit_code, 1) << replay.out;
  // One tick waited out would cost the default --timeout, 10 s.
  EXPECT_LE(replay.wall_s, 3.0 * clean.wall_s + 5.0) << replay.out;
  EXPECT_EQ(replay.out.find("did not answer"), std::string::npos) << replay.out;
  EXPECT_NE(replay.out.find("4 messages do not decode: R1.DETECTIONS 3, R3.IMAGE 1"), std::string::npos)
      << replay.out;
  EXPECT_NE(replay.out.find("R2: 3 ticks lack another robot's DETECTIONS in the log"), std::string::npos)
      << replay.out;
  EXPECT_NE(replay.out.find("DIFFERENT"), std::string::npos) << replay.out;
  // The replayed R1 publishes the detections the log lost.
  EXPECT_NE(replay.out.find("R1.DETECTIONS               60         3         10  not in the log"),
            std::string::npos)
      << replay.out;
}

// Undecodable JPEG. In a log whose frames the recorder encoded, a JPEG
// that does not decode is damage (the recorder writes decodable ones): named,
// exit 1. In a log of a run whose robots saw JPEG, the live robots decoded
// the logged bytes: the replay's robot refusing them is a difference, named
// on R<i>.DETECTIONS at its tick.
TEST_F(ReplayLogs, UndecodableJpegIsNamed) {
  const auto garble = [](const std::string& channel, std::vector<uint8_t>* data) {
    if (channel != "R2.IMAGE") return false;
    omniform_msgs::frame_t frame = Frame(*data);
    if (frame.tick < 10 || frame.tick > 12 || frame.size < 64) return false;
    for (size_t k = 0; k < 64; ++k) frame.data[k] = 0;  // no SOI marker, no header
    *data = Encoded(frame);
    return true;
  };
  const std::string lossy = dir_ + "/undecodable_lossy.lcm";
  ASSERT_EQ(Rewrite(Log("jpeg"), lossy, garble), 3);
  const ToolRun clean = Replay(Log("jpeg"));
  const ToolRun replay = Replay(lossy);
  EXPECT_EQ(replay.result.exit_code, 1) << replay.out;
  EXPECT_NE(replay.out.find("R2: 3 logged JPEG frames do not decode"), std::string::npos) << replay.out;
  EXPECT_NE(replay.out.find("first at tick 10"), std::string::npos) << replay.out;
  EXPECT_LE(replay.wall_s, 3.0 * clean.wall_s + 5.0) << replay.out;

  const std::string bus = dir_ + "/undecodable_bus.lcm";
  ASSERT_EQ(Rewrite(Log("jpeg_bus"), bus, garble), 3);
  const ToolRun on_bus = Replay(bus);
  EXPECT_EQ(on_bus.result.exit_code, 1) << on_bus.out;
  // Of ticks 10..12, those the live robot did not reject already (a frame
  // the simulated link corrupted).
  const size_t row = on_bus.out.find("R2.DETECTIONS");
  ASSERT_NE(row, std::string::npos) << on_bus.out;
  const std::string line = on_bus.out.substr(row, on_bus.out.find('\n', row) - row);
  EXPECT_NE(line.find("frame_rejected 0 (log) vs 1 (replay)"), std::string::npos) << line;
  EXPECT_EQ(line.find("         0         -"), std::string::npos) << line;
}

// Garbage between events (stray bytes, a header with the magic word and an
// impossible channel length): the reader skips it and resynchronises, the
// replay names the damage and exits 1, and every event around it replays
// identically.
TEST_F(ReplayLogs, GarbageBetweenEventsIsSkippedAndNamed) {
  const std::string garbage = dir_ + "/garbage.lcm";
  {
    std::ifstream in(Log("raw"), std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // The start of an event near the middle: insert before it.
    const char magic[] = {'\xed', '\xa1', '\xda', '\x01'};
    size_t at = bytes.size() / 2;
    while (at + 4 < bytes.size() && !std::equal(magic, magic + 4, bytes.begin() + static_cast<std::ptrdiff_t>(at))) ++at;
    ASSERT_LT(at + 4, bytes.size());
    std::vector<char> junk(777, '\x5a');
    const char fake[] = {'\xed', '\xa1', '\xda', '\x01', 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 1,
                         0, 0, '\x13', '\x88', 0, 0, 0, 4};  // channel length 5000
    junk.insert(junk.begin() + 300, fake, fake + sizeof(fake));
    bytes.insert(bytes.begin() + static_cast<std::ptrdiff_t>(at), junk.begin(), junk.end());
    std::ofstream out(garbage, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  const ToolRun replay = Replay(garbage);
  EXPECT_EQ(replay.result.exit_code, 1) << replay.out;
  EXPECT_NE(replay.out.find("log: corrupt at byte"), std::string::npos) << replay.out;
  EXPECT_NE(replay.out.find("identical on what could be replayed, but the log is incomplete"), std::string::npos)
      << replay.out;
}

// Every log a run writes carries the run's clock, never decreasing
// (DESIGN.md "Time"): simulated time, each frame at its tick's time — with
// frames raw, JPEG-encoded by the recorder's encoders, or JPEG already.
TEST_F(ReplayLogs, EventTimesNeverDecreaseInEveryLog) {
  for (const char* name : {"raw", "jpeg", "jpeg_bus", "realtime"}) {
    lcm::LogFile log(Log(name), "r");
    ASSERT_TRUE(log.good()) << name;
    int64_t previous = 0;
    int backwards = 0;
    int frames = 0;
    int events = 0;
    while (const lcm::LogEvent* event = log.readNextEvent()) {
      ++events;
      if (event->timestamp < previous) ++backwards;
      previous = std::max(previous, event->timestamp);
      if (std::string(event->channel).find(".IMAGE") != std::string::npos) {
        const auto* data = static_cast<const uint8_t*>(event->data);
        EXPECT_EQ(Frame(std::vector<uint8_t>(data, data + event->datalen)).utime, event->timestamp) << name;
        ++frames;
      }
    }
    EXPECT_EQ(backwards, 0) << name << ": of " << events << " events";
    EXPECT_GE(frames, 120) << name;
    EXPECT_GE(previous, 1900000) << name << ": the log spans the simulated time";
  }
}

}  // namespace
