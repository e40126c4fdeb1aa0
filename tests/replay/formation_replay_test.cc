// formation_replay end to end: a short lockstep log of the paper scenario
// written by the built formation_sim, replayed by the built formation_replay.
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <opencv2/core/persistence.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "omniform/messages/messages.h"
#include "tools/tool_runner.h"

namespace {

using omniform::testing::RunTool;
using omniform::testing::ToolResult;

const std::string kBinary = OMNIFORM_BINARY_DIR;
const std::string kSource = OMNIFORM_SOURCE_DIR;
const std::string kReplay = kBinary + "/formation_replay";
// Generous: each replayed tick renders nothing but runs three robots' vision,
// which under ASan/TSan is slow; none of the assertions is on time.
constexpr double kToolTimeoutS = 600;

struct Channel {
  int robot = 0;
  int compared = 0;
  int differing = 0;
  int first_tick = -1;
  std::string first_detail;
};

struct Summary {
  bool read = false;
  int identical = -1;
  int log_complete = -1;
  int ticks_replayed = -1;
  int first_open_tick = -2;
  double wall_s = -1;
  std::vector<std::string> log_problems;
  int unanswered = -1;  // robots with an unanswered tick
  std::map<std::string, Channel> channels;
};

Summary ReadSummary(const std::string& path) {
  Summary s;
  cv::FileStorage fs(path, cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  if (!fs.isOpened()) return s;
  s.read = true;
  s.identical = static_cast<int>(fs["identical"]);
  s.log_complete = static_cast<int>(fs["log_complete"]);
  s.ticks_replayed = static_cast<int>(fs["ticks_replayed"]);
  s.first_open_tick = static_cast<int>(fs["first_open_tick"]);
  s.wall_s = static_cast<double>(fs["wall_s"]);
  for (const cv::FileNode& problem : fs["log_problems"]) s.log_problems.push_back(static_cast<std::string>(problem));
  s.unanswered = static_cast<int>(fs["unanswered"].size());
  for (const cv::FileNode& node : fs["channels"]) {
    Channel c;
    c.robot = static_cast<int>(node["robot"]);
    c.compared = static_cast<int>(node["compared"]);
    c.differing = static_cast<int>(node["differing"]);
    c.first_tick = static_cast<int>(node["first_tick"]);
    c.first_detail = static_cast<std::string>(node["first_detail"]);
    s.channels[static_cast<std::string>(node["channel"])] = c;
  }
  return s;
}

class FormationReplay : public ::testing::Test {
 protected:
  // One 3 s lockstep run (60 ticks, 3 robots, full vision) for every test.
  static void SetUpTestSuite() {
    dir_ = kBinary + "/replay_test";
    std::filesystem::create_directories(dir_);
    log_ = dir_ + "/paper_switching_3s.lcm";
    sim_ = RunTool({kBinary + "/formation_sim", "--inproc", kSource + "/configs/paper_switching.yaml",
                    "--duration", "3", "--quiet", "--log", log_},
                   -1, 0, kToolTimeoutS);
  }

  void SetUp() override {
    ASSERT_EQ(sim_.exit_code, 0) << sim_.stderr_text;
    ASSERT_TRUE(std::filesystem::exists(log_));
  }

  static std::string dir_;
  static std::string log_;
  static ToolResult sim_;
};

std::string FormationReplay::dir_;
std::string FormationReplay::log_;
ToolResult FormationReplay::sim_;

TEST_F(FormationReplay, LockstepLogReplaysBitIdentically) {
  const std::string json = dir_ + "/identical.json";
  const ToolResult replay = RunTool({kReplay, log_, "--json", json, "--quiet"}, -1, 0, kToolTimeoutS);
  EXPECT_EQ(replay.exit_code, 0) << replay.stderr_text;
  const Summary s = ReadSummary(json);
  ASSERT_TRUE(s.read);
  EXPECT_EQ(s.identical, 1);
  EXPECT_EQ(s.log_complete, 1);
  EXPECT_EQ(s.first_open_tick, -1);
  // 3 s at ΔT = 50 ms: ticks 0..59 carry frames, tick 60 ends the run.
  EXPECT_GE(s.ticks_replayed, 60);
  for (int robot = 1; robot <= 3; ++robot) {
    for (const char* suffix : {"CMD", "DETECTIONS"}) {
      const std::string name = "R" + std::to_string(robot) + "." + suffix;
      ASSERT_EQ(s.channels.count(name), 1u) << name;
      EXPECT_EQ(s.channels.at(name).compared, 60) << name;  // one per frame
      EXPECT_EQ(s.channels.at(name).differing, 0) << name << ": " << s.channels.at(name).first_detail;
    }
  }
  for (const auto& [name, channel] : s.channels) {
    EXPECT_EQ(channel.differing, 0) << name << " at tick " << channel.first_tick << ": " << channel.first_detail;
  }
  // Followers estimate their leaders every frame: R2 one, R3 two.
  EXPECT_EQ(s.channels.at("R2.LEADER_ESTIMATE").compared, 60);
  EXPECT_EQ(s.channels.at("R3.LEADER_ESTIMATE").compared, 120);
  EXPECT_GE(s.channels.at("R2.MODE").compared, 1);  // the initial entry at least
}

TEST_F(FormationReplay, SubsetOfRobotsReplaysOnTheOthersLoggedOutputs) {
  const std::string json = dir_ + "/subset.json";
  const ToolResult replay = RunTool({kReplay, log_, "--robots", "3", "--json", json, "--quiet"}, -1, 0, kToolTimeoutS);
  EXPECT_EQ(replay.exit_code, 0) << replay.stderr_text;
  const Summary s = ReadSummary(json);
  ASSERT_TRUE(s.read);
  EXPECT_EQ(s.identical, 1);
  EXPECT_EQ(s.channels.count("R1.CMD"), 0u);
  ASSERT_EQ(s.channels.count("R3.CMD"), 1u);
  EXPECT_EQ(s.channels.at("R3.CMD").compared, 60);
  EXPECT_EQ(s.channels.at("R3.CMD").differing, 0) << s.channels.at("R3.CMD").first_detail;
}

TEST_F(FormationReplay, AlteredCommandIsReportedAtItsTick) {
  // The log rewritten with one command changed: R2's v at tick 30, by 1 mm/s.
  const std::string altered = dir_ + "/altered.lcm";
  {
    lcm::LogFile in(log_, "r");
    lcm::LogFile out(altered, "w");
    ASSERT_TRUE(in.good() && out.good());
    int changed = 0;
    while (const lcm::LogEvent* event = in.readNextEvent()) {
      lcm::LogEvent copy = *event;
      std::vector<uint8_t> data(static_cast<const uint8_t*>(event->data),
                                static_cast<const uint8_t*>(event->data) + event->datalen);
      if (event->channel == "R2.CMD") {
        omniform_msgs::command_t command{};
        ASSERT_EQ(command.decode(data.data(), 0, static_cast<int>(data.size())), static_cast<int>(data.size()));
        if (command.tick == 30) {
          command.v += 0.001;
          ++changed;
          ASSERT_EQ(command.encode(data.data(), 0, static_cast<int>(data.size())), static_cast<int>(data.size()));
        }
      }
      copy.data = data.data();
      ASSERT_EQ(out.writeEvent(&copy), 0);
    }
    ASSERT_EQ(changed, 1);
  }
  const std::string json = dir_ + "/altered.json";
  const ToolResult replay = RunTool({kReplay, altered, "--json", json, "--quiet"}, -1, 0, kToolTimeoutS);
  EXPECT_EQ(replay.exit_code, 1) << replay.stderr_text;
  const Summary s = ReadSummary(json);
  ASSERT_TRUE(s.read);
  EXPECT_EQ(s.identical, 0);
  EXPECT_EQ(s.log_complete, 1);
  const Channel& cmd = s.channels.at("R2.CMD");
  EXPECT_EQ(cmd.differing, 1);
  EXPECT_EQ(cmd.first_tick, 30);
  EXPECT_EQ(cmd.first_detail.rfind("v ", 0), 0u) << cmd.first_detail;
  // Only the altered output differs: the replay did not follow the log's command.
  for (const auto& [name, channel] : s.channels) {
    if (name != "R2.CMD") {
      EXPECT_EQ(channel.differing, 0) << name << ": " << channel.first_detail;
    }
  }
}

TEST_F(FormationReplay, TruncatedLogExitsOneWithWhatWasReplayed) {
  const std::string truncated = dir_ + "/truncated.lcm";
  {
    std::ifstream in(log_, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    bytes.resize(bytes.size() * 6 / 10 + 123);  // inside some frame's pixels, most likely
    std::ofstream out(truncated, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  const std::string json = dir_ + "/truncated.json";
  const ToolResult replay = RunTool({kReplay, truncated, "--json", json, "--quiet"}, -1, 0, kToolTimeoutS);
  EXPECT_EQ(replay.exit_code, 1) << replay.stderr_text;
  EXPECT_EQ(replay.term_signal, 0);
  const Summary s = ReadSummary(json);
  ASSERT_TRUE(s.read);
  EXPECT_EQ(s.log_complete, 0);
  EXPECT_EQ(s.identical, 1);  // what could be replayed is still identical
  // About 60 % of 60 ticks, less the tick the cut falls in.
  EXPECT_GT(s.ticks_replayed, 20);
  EXPECT_LT(s.ticks_replayed, 50);
  EXPECT_EQ(s.channels.at("R1.CMD").compared, s.ticks_replayed);
}

// Damaged frame messages cost no waiting: R2's frames of ticks 10..14 decode
// but carry another time (a node would not answer them), R3's of tick 20 has
// an array length the guarded decoder refuses. The replay ends in about the
// time of the clean one — not a --timeout (10 s) per unanswered tick — with
// exit 1 and the damage named.
TEST_F(FormationReplay, DamagedFramesCostSimulatedTimeOnly) {
  const std::string damaged = dir_ + "/damaged_frames.lcm";
  {
    lcm::LogFile in(log_, "r");
    lcm::LogFile out(damaged, "w");
    ASSERT_TRUE(in.good() && out.good());
    int retimed = 0;
    int refused = 0;
    while (const lcm::LogEvent* event = in.readNextEvent()) {
      lcm::LogEvent copy = *event;
      std::vector<uint8_t> data(static_cast<const uint8_t*>(event->data),
                                static_cast<const uint8_t*>(event->data) + event->datalen);
      if (event->channel == "R2.IMAGE" || event->channel == "R3.IMAGE") {
        omniform_msgs::frame_t frame{};
        ASSERT_EQ(frame.decode(data.data(), 0, static_cast<int>(data.size())), static_cast<int>(data.size()));
        if (event->channel == "R2.IMAGE" && frame.tick >= 10 && frame.tick < 15) {
          frame.utime = 0;
          ASSERT_EQ(frame.encode(data.data(), 0, static_cast<int>(data.size())), static_cast<int>(data.size()));
          ++retimed;
        } else if (event->channel == "R3.IMAGE" && frame.tick == 20) {
          // The big-endian `size` field (after hash, utime, robot, tick,
          // camera_id, width, height, format): far more bytes than follow.
          const size_t at = 8 + 8 + 4 + 8 + 4 + 4 + 4 + 1;
          for (size_t k = 0; k < 4; ++k) data[at + k] = k == 0 ? 0x7f : 0xff;
          ++refused;
        }
      }
      copy.data = data.data();
      ASSERT_EQ(out.writeEvent(&copy), 0);
    }
    ASSERT_EQ(retimed, 5);
    ASSERT_EQ(refused, 1);
  }
  const std::string clean_json = dir_ + "/damaged_frames_clean.json";
  const ToolResult clean = RunTool({kReplay, log_, "--json", clean_json, "--quiet"}, -1, 0, kToolTimeoutS);
  ASSERT_EQ(clean.exit_code, 0) << clean.stderr_text;
  const Summary c = ReadSummary(clean_json);
  const std::string json = dir_ + "/damaged_frames.json";
  const ToolResult replay = RunTool({kReplay, damaged, "--json", json, "--quiet"}, -1, 0, kToolTimeoutS);
  EXPECT_EQ(replay.exit_code, 1) << replay.stderr_text;
  const Summary s = ReadSummary(json);
  ASSERT_TRUE(s.read && c.read);
  std::printf("replay: clean log %.2f s, damaged frames %.2f s of wall time\n", c.wall_s, s.wall_s);
  // One unanswered tick would cost 10 s (the default --timeout).
  EXPECT_LT(s.wall_s, 2.0 * c.wall_s + 3.0) << "clean: " << c.wall_s << " s";
  EXPECT_EQ(s.unanswered, 0);
  EXPECT_EQ(s.log_complete, 0);
  EXPECT_EQ(s.ticks_replayed, c.ticks_replayed);
  std::string problems;
  for (const std::string& p : s.log_problems) problems += p + "\n";
  EXPECT_NE(problems.find("R2: 5 frames damaged"), std::string::npos) << problems;
  EXPECT_NE(problems.find("first at tick 10"), std::string::npos) << problems;
  EXPECT_NE(problems.find("1 messages do not decode"), std::string::npos) << problems;
  // R2's replay lacks those frames: its outputs differ from the log's.
  EXPECT_EQ(s.identical, 0);
  EXPECT_EQ(s.channels.at("R2.CMD").compared, 55);
}

TEST_F(FormationReplay, MissingFileAndBadOptionsExitTwo) {
  const ToolResult missing = RunTool({kReplay, dir_ + "/no_such.lcm"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.stderr_text.find("no_such.lcm: no such file"), std::string::npos) << missing.stderr_text;
  const ToolResult none = RunTool({kReplay});
  EXPECT_EQ(none.exit_code, 2);
  const ToolResult unknown = RunTool({kReplay, log_, "--bogus", "1"});
  EXPECT_EQ(unknown.exit_code, 2) << unknown.stderr_text;
  const ToolResult robot = RunTool({kReplay, log_, "--robots", "2,7"});
  EXPECT_EQ(robot.exit_code, 2);
  EXPECT_NE(robot.stderr_text.find("--robots: robot 7 is not in the scenario"), std::string::npos)
      << robot.stderr_text;
  const ToolResult config = RunTool({kReplay, log_, "--config", dir_ + "/no_such.yaml"});
  EXPECT_EQ(config.exit_code, 2) << config.stderr_text;
}

}  // namespace
