#include "omniform/replay/logged_run.h"

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "omniform/messages/messages.h"
#include "omniform/replay/log_event_reader.h"

namespace omniform::replay {
namespace {

class LogWriter {
 public:
  explicit LogWriter(const std::string& path) : file_(path, "w") {}
  template <typename Message>
  void Write(const std::string& channel, const Message& message) {
    std::vector<uint8_t> data(static_cast<size_t>(message.getEncodedSize()));
    message.encode(data.data(), 0, static_cast<int>(data.size()));
    lcm::LogEvent event;
    event.eventnum = count_++;
    event.timestamp = count_;
    event.channel = channel;
    event.datalen = static_cast<int32_t>(data.size());
    event.data = data.data();
    file_.writeEvent(&event);
  }

 private:
  lcm::LogFile file_;
  int64_t count_ = 0;
};

omniform_msgs::sim_clock_t Clock(int64_t tick, bool running = true) {
  omniform_msgs::sim_clock_t c{};
  c.tick = tick;
  c.utime = tick * 50000;
  c.running = running;
  return c;
}

omniform_msgs::frame_t Frame(int robot, int64_t tick) {
  omniform_msgs::frame_t f{};
  f.utime = tick * 50000;  // the simulator stamps a frame with its tick's time
  f.robot = robot;
  f.tick = tick;
  f.size = 4;
  f.data.assign(4, 7);
  return f;
}

omniform_msgs::detections_t Detections(int robot, int64_t tick) {
  omniform_msgs::detections_t d{};
  d.robot = robot;
  d.tick = tick;
  return d;
}

omniform_msgs::leader_estimate_t Estimate(int robot, int leader, int64_t tick) {
  omniform_msgs::leader_estimate_t e{};
  e.robot = robot;
  e.leader = leader;
  e.tick = tick;
  return e;
}

omniform_msgs::formation_t Formation(int seq, const std::string& shape, int64_t tick) {
  omniform_msgs::formation_t f{};
  f.seq = seq;
  f.shape = shape;
  f.tick = tick;
  return f;
}

omniform_msgs::command_t Command(int robot, int64_t tick, double v) {
  omniform_msgs::command_t c{};
  c.robot = robot;
  c.tick = tick;
  c.v = v;
  return c;
}

// The formation in force at a follower's frame k is the last one logged that
// was decided on a frame before k (FollowerController's rule), wherever it
// sits in the log relative to the frame's inputs.
TEST(LoggedRun, FormationInForceIsTheLastOneDecidedBeforeTheFrame) {
  const std::string path =
      std::filesystem::temp_directory_path() / ("logged_run_" + std::to_string(getpid()) + ".lcm");
  {
    LogWriter log(path);
    using namespace messages;
    log.Write(kTeamFormationChannel, Formation(0, "triangle", 0));        // event 0
    log.Write(kSimClockChannel, Clock(0));
    log.Write(RobotChannel(2, kImage), Frame(2, 0));
    log.Write(RobotChannel(2, kDetections), Detections(2, 0));
    log.Write(kTeamFormationChannel, Formation(1, "in_line", 0));         // decided on frame 0: from frame 1 on
    log.Write(RobotChannel(2, kLeaderEstimate), Estimate(2, 1, 0));       // completes frame 0
    log.Write(RobotChannel(2, kCommand), Command(2, 0, 0.1));
    log.Write(kSimClockChannel, Clock(1));
    log.Write(RobotChannel(2, kImage), Frame(2, 1));
    log.Write(RobotChannel(2, kDetections), Detections(2, 1));
    log.Write(RobotChannel(2, kLeaderEstimate), Estimate(2, 1, 1));       // completes frame 1
    log.Write(kTeamFormationChannel, Formation(2, "triangle", 1));        // decided on frame 1: from frame 2 on
    log.Write(RobotChannel(2, kCommand), Command(2, 1, 0.2));
    log.Write(kSimClockChannel, Clock(2));
    log.Write(RobotChannel(2, kImage), Frame(2, 2));
    log.Write(RobotChannel(2, kDetections), Detections(2, 2));
    log.Write(RobotChannel(2, kLeaderEstimate), Estimate(2, 1, 2));
    log.Write(RobotChannel(2, kCommand), Command(2, 2, 0.3));
    log.Write(kSimClockChannel, Clock(3, false));
  }
  const LoggedRun run = ReadLoggedRun(path);
  EXPECT_TRUE(run.Complete());
  ASSERT_EQ(run.ticks.size(), 4u);
  EXPECT_TRUE(run.ticks[0].closed);
  EXPECT_TRUE(run.ticks[2].closed);
  EXPECT_FALSE(run.ticks[3].closed);
  EXPECT_TRUE(run.ended);
  EXPECT_EQ(run.ticks[0].image_offsets.count(2), 1u);
  EXPECT_EQ(run.ticks[1].detections_bytes.count(2), 1u);
  ASSERT_EQ(run.formations.size(), 3u);
  // Frame 0: nothing was decided before it (the config's initial formation holds).
  EXPECT_EQ(run.formation_in_force.count({2, 0}), 0u);
  // Frame 1: seq 1, although it was logged among frame 0's inputs.
  ASSERT_EQ(run.formation_in_force.count({2, 1}), 1u);
  EXPECT_EQ(run.formations[run.formation_in_force.at({2, 1})].message.shape, "in_line");
  // Frame 2: seq 2, logged after frame 1 was complete.
  ASSERT_EQ(run.formation_in_force.count({2, 2}), 1u);
  EXPECT_EQ(run.formation_in_force.at({2, 2}), 2u);
  EXPECT_EQ(run.outputs.robots.at(2).commands.at(1).v, 0.2);
  EXPECT_EQ(run.outputs.formations.size(), 3u);
  std::remove(path.c_str());
}

// A frame that decodes but is damaged — its time is not its tick's, or it
// names a tick the log does not hold — is refused, per robot and tick, and
// not indexed for replay (a node would not answer it: the replay would wait
// for nothing); the log is then not complete.
TEST(LoggedRun, FramesWhoseTickOrTimeIsNotTheLogsAreRefused) {
  const std::string path =
      std::filesystem::temp_directory_path() / ("refused_frames_" + std::to_string(getpid()) + ".lcm");
  {
    LogWriter log(path);
    using namespace messages;
    omniform_msgs::frame_t late = Frame(2, 1);
    late.utime = 0;
    omniform_msgs::frame_t elsewhere = Frame(3, 1);
    elsewhere.tick = 1001;
    elsewhere.utime = 1001 * 50000;
    log.Write(kSimClockChannel, Clock(0));
    log.Write(RobotChannel(2, kImage), Frame(2, 0));
    log.Write(RobotChannel(3, kImage), Frame(3, 0));
    log.Write(kSimClockChannel, Clock(1));
    log.Write(RobotChannel(2, kImage), late);
    log.Write(RobotChannel(3, kImage), elsewhere);
    log.Write(kSimClockChannel, Clock(2, false));
  }
  const LoggedRun run = ReadLoggedRun(path);
  EXPECT_FALSE(run.Complete());
  EXPECT_EQ(0, run.rejected);  // they do decode
  ASSERT_EQ(run.ticks.size(), 3u);
  EXPECT_EQ(run.ticks[0].image_offsets.size(), 2u);
  EXPECT_TRUE(run.ticks[1].image_offsets.empty());
  ASSERT_EQ(run.refused_frames.size(), 2u);
  EXPECT_EQ(run.refused_frames.at(2), std::vector<int64_t>{1});
  EXPECT_EQ(run.refused_frames.at(3), std::vector<int64_t>{1001});
  std::remove(path.c_str());
}

TEST(LoggedRun, NotALogThrowsNamingTheFile) {
  const std::string path =
      std::filesystem::temp_directory_path() / ("not_a_log_" + std::to_string(getpid()) + ".lcm");
  std::FILE* file = std::fopen(path.c_str(), "w");
  std::fputs("%YAML:1.0\nname: x\n", file);
  std::fclose(file);
  try {
    ReadLoggedRun(path);
    FAIL() << "no throw";
  } catch (const LogReadError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": not an LCM log"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace omniform::replay
