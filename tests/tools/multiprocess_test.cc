// The distributed deployment (issue 7 item 3): formation_sim and one
// formation_node per robot as separate processes over udpm://, inside a
// private network namespace that the test makes (unshare -n; multicast only
// on its own loopback, never on the host's network). Same scenario and the
// same outcome as in-process; and a follower's process killed mid-run is
// noticed by its teammates within 1.5 s.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "tools/logged_run.h"
#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

using ::testing::HasSubstr;

const std::string kBin = std::string(OMNIFORM_BINARY_DIR);
const std::string kConfig = std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml";
const char* kUrl = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";

// The namespace's loopback, up, with multicast routed on it.
const char* kNetwork = "ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo && ";

bool CanMakeNetworkNamespace() {
  return std::system("unshare -n sh -c 'ip link set lo up' >/dev/null 2>&1") == 0;
}

std::string Node(int robot, const std::string& log_dir) {
  // --duration (wall seconds): a node must never outlive a failed test.
  return kBin + "/formation_node --robot " + std::to_string(robot) + " " + kConfig + " --duration 300 --lcm-url '" +
         kUrl + "' --quiet 2>" + log_dir + "/node" + std::to_string(robot) + ".err";
}

// Frames travel as over any udpm:// deployment: JPEG (formation_sim's default there).
std::string Sim(double duration, const std::string& log) {
  return "timeout 300 " + kBin + "/formation_sim " + kConfig + " --duration " + std::to_string(duration) +
         " --lcm-url '" + kUrl + "' --log " + log;
}

TEST(MultiProcess, UdpmRunKeepsTheTriangleLikeInProcess) {
  if (!CanMakeNetworkNamespace()) GTEST_SKIP() << "unshare -n is not permitted here: no private network namespace";
  const std::string dir = MakeTempDir();
  const std::string log = dir + "/run.lcm";
  const std::string script = std::string(kNetwork) + Node(1, dir) + " & " + Node(2, dir) + " & " + Node(3, dir) +
                             " & " + Sim(12, log) + "; status=$?; wait; exit $status";
  const ToolResult result = RunTool({"/usr/bin/unshare", "-n", "sh", "-c", script}, -1, 0, 600);
  ASSERT_EQ(0, result.exit_code) << result.stderr_text;
  EXPECT_THAT(result.stderr_text, HasSubstr("stopped (finished) at t = 12.00 s: 240 ticks"));
  EXPECT_THAT(result.stderr_text, HasSubstr(" 0 missed commands"));
  EXPECT_THAT(result.stderr_text, HasSubstr(" 0 handler errors"));
  const LoggedRun run = ReadLog(log);
  EXPECT_EQ(3 * 240, run.commands);  // every node answered every tick, over the network
  ASSERT_GT(run.modes.count(3), 0u);
  EXPECT_EQ("S13S23C", run.modes.at(3).back()) << ModeHistory(run);
  EXPECT_EQ("SB12C", run.modes.at(2).back());
  // The in-process test's bounds (formation_sim_test): JPEG frames over the
  // network instead of raw ones change the noise, not the outcome.
  EXPECT_LT(WorstTriangleError(run, 160), 0.10);
  EXPECT_EQ(0, ContactTicks(run)) << "ticks with a truck touching something";
}

TEST(MultiProcess, AKilledFollowerIsNoticedWithinOneAndAHalfSeconds) {
  if (!CanMakeNetworkNamespace()) GTEST_SKIP() << "unshare -n is not permitted here: no private network namespace";
  const std::string dir = MakeTempDir();
  const std::string log = dir + "/run.lcm";
  // R2's node is killed (SIGKILL: no goodbye heartbeat) 5 s of wall time
  // after the start; the simulator runs on without it.
  const std::string script = std::string(kNetwork) + Node(1, dir) + " & " + Node(2, dir) + " & two=$!; " +
                             Node(3, dir) + " & " + Sim(30, log) + " & sim=$!; sleep 5; kill -9 $two; " +
                             "wait $sim; status=$?; wait; exit $status";
  const ToolResult result = RunTool({"/usr/bin/unshare", "-n", "sh", "-c", script}, -1, 0, 600);
  ASSERT_EQ(0, result.exit_code) << result.stderr_text;
  EXPECT_THAT(result.stderr_text, HasSubstr("simulator: R2 lost: no heartbeat for"));
  EXPECT_THAT(result.stderr_text, HasSubstr("lost robots: 2"));
  const LoggedRun run = ReadLog(log);
  ASSERT_GT(run.last_event_us.count("R2.HEARTBEAT"), 0u);
  const int64_t last_heartbeat = run.last_event_us.at("R2.HEARTBEAT");
  // R3 drops R2 as a leader: its next mode follows R1 alone, and says why.
  const LoggedMode* noticed = nullptr;
  ASSERT_GT(run.mode_events.count(3), 0u);
  for (const LoggedMode& m : run.mode_events.at(3)) {
    if (m.event_us > last_heartbeat && m.mode.guard.find("R2 lost") != std::string::npos) {
      noticed = &m;
      break;
    }
  }
  ASSERT_NE(nullptr, noticed) << "R3 never said that R2 was lost";
  EXPECT_EQ("SB13C", noticed->mode.mode);
  const double delay_s = static_cast<double>(noticed->event_us - last_heartbeat) * 1e-6;
  std::printf("R2 killed: R3 noticed %.2f s after R2's last heartbeat (%s)\n", delay_s, noticed->mode.guard.c_str());
  EXPECT_LE(delay_s, 1.5);
  // And goes on safely: R1 and R3 keep moving, nothing touches anything.
  ASSERT_FALSE(run.truth.empty());
  const int64_t last_tick = run.truth.rbegin()->first;
  EXPECT_EQ(600, last_tick);
  const auto& end = run.truth.at(last_tick);
  EXPECT_GT(end.at(1).x - run.truth.begin()->second.at(1).x, 3.0);  // R1 drove its path
  EXPECT_LT(std::hypot(end.at(3).x - end.at(1).x, end.at(3).y - end.at(1).y), 2.0);  // R3 still with R1
  EXPECT_EQ(0, ContactTicks(run)) << "ticks with a truck touching something";
}

}  // namespace
}  // namespace omniform::testing
