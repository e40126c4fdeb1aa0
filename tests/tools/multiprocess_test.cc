// The distributed deployment (docs/DESIGN.md "Processes and data flow"): formation_sim and one
// formation_node per robot as separate processes over udpm://, inside a
// private network namespace that the test makes (unshare -n; multicast only
// on its own loopback, never on the host's network). Same scenario and the
// same outcome as in-process; and a follower's process killed mid-run is
// noticed by its teammates within 1.5 s.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tools/logged_run.h"
#include "tools/network_namespace.h"
#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

using ::testing::HasSubstr;

const std::string kBin = std::string(OMNIFORM_BINARY_DIR);
const std::string kConfig = std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml";
// Why a test is skipped without a network namespace. tests/tools/CMakeLists.txt
// gives this text to ctest as SKIP_REGULAR_EXPRESSION, so that a skipped run
// reads "Skipped", not "Passed"; .ci/run fails when it is skipped on a machine
// where `unshare -n` works.
const char* kNoNetworkNamespace = "multiprocess_test: unshare -n is not permitted here: no private network namespace";

// Robot `robot`'s node on the paper's scenario (network_namespace.h).
std::string Node(int robot, const std::string& log_dir) { return BackgroundNode(kBin, robot, kConfig, log_dir); }

// Frames travel as over any udpm:// deployment: JPEG (formation_sim's default
// there); `log_frames` jpeg keeps them in the log as they went.
std::string Sim(double duration, const std::string& log, const std::string& log_frames = "none") {
  return "timeout 300 " + kBin + "/formation_sim " + kConfig + " --duration " + std::to_string(duration) +
         " --lcm-url '" + kNamespaceUrl + "' --log " + log + " --log-frames " + log_frames;
}

// Under ThreadSanitizer four processes run at a tenth of real time: the run
// stops before the box (12 s: the triangle's bounds only), so that the
// script's own 300 s limit holds.
#if defined(__SANITIZE_THREAD__)
constexpr int kUdpmRunSeconds = 12;
constexpr int kKillRunSeconds = 12;
#else
constexpr int kUdpmRunSeconds = 40;
constexpr int kKillRunSeconds = 30;
#endif

TEST(MultiProcess, UdpmRunKeepsTheTriangleLikeInProcess) {
  if (!CanMakeNetworkNamespace()) GTEST_SKIP() << kNoNetworkNamespace;
  const std::string dir = MakeTempDir();
  const std::string log = dir + "/run.lcm";
  // 40 s: past R3's detour round the box (t ≈ 25–36 s, Figs. 11–12).
  const int ticks = kUdpmRunSeconds * 20;
  const std::string script = Node(1, dir) + Node(2, dir) + Node(3, dir) + Sim(kUdpmRunSeconds, log, "jpeg") +
                             "; status=$?; " + WaitForNodes({1, 2, 3}, dir) + "exit $status";
  const ToolResult result = RunInNetworkNamespace(script, 600);
  ASSERT_EQ(0, result.exit_code) << result.stderr_text;
  ExpectNoSanitizerReport("formation_sim", result.stderr_text);
  for (int robot : {1, 2, 3}) {
    const NodeOutcome node = ReadNode(robot, dir);
    EXPECT_EQ(0, node.exit_code) << "R" << robot << "'s node:\n" << node.stderr_text;
    ExpectNoSanitizerReport("R" + std::to_string(robot) + "'s node", node.stderr_text);
  }
  EXPECT_THAT(result.stderr_text, HasSubstr("stopped (finished) at t = " + std::to_string(kUdpmRunSeconds) +
                                              ".00 s: " + std::to_string(ticks) + " ticks"));
  EXPECT_THAT(result.stderr_text, HasSubstr(" 0 missed commands"));
  EXPECT_THAT(result.stderr_text, HasSubstr(" 0 handler errors"));
  const LoggedRun run = ReadLog(log);
  EXPECT_EQ(3 * ticks, run.commands);  // every node answered every tick, over the network
  ASSERT_GT(run.modes.count(3), 0u);
  if (kUdpmRunSeconds >= 36) {
    EXPECT_NE(std::find(run.modes.at(3).begin(), run.modes.at(3).end(), "SD23oC"), run.modes.at(3).end())
        << ModeHistory(run);
  }
  EXPECT_EQ("S13S23C", run.modes.at(3).back()) << ModeHistory(run);
  EXPECT_EQ("SB12C", run.modes.at(2).back());
  // The in-process test's bounds (formation_sim_test): JPEG frames over the
  // network instead of raw ones change the noise, not the outcome. R2's
  // slot through the sinusoid, the whole triangle after R3's detour.
  const SlotError r2 = WorstR2SlotError(run, 100, ticks);
  EXPECT_LT(r2.separation, 0.05);
  EXPECT_LT(r2.bearing, 5.0 * 3.14159265358979323846 / 180);
  EXPECT_LT(WorstTriangleError(run, ticks - 80), 0.10);
  EXPECT_EQ(0, ContactTicks(run)) << "ticks with a truck touching something";
  // The multi-process log replays in one process, bit for bit: each node
  // took the same JPEG frames, and the teammates' messages it waited for,
  // tick by tick (its first 10 s: the replay's own time stays small).
  const ToolResult replay =
      RunTool({"/bin/sh", "-c", kBin + "/formation_replay " + log + " --max-ticks 200 1>&2"}, -1, 0, 300);
  EXPECT_EQ(0, replay.exit_code) << replay.stderr_text;
  EXPECT_THAT(replay.stderr_text, HasSubstr("identical: every output of every replayed tick is bit for bit the logged one"));
}

TEST(MultiProcess, NoNodeAfterTheWaitFailsTheRunUnlessAllowed) {
  if (!CanMakeNetworkNamespace()) GTEST_SKIP() << kNoNetworkNamespace;
  const std::string sim =
      kBin + "/formation_sim " + kConfig + " --duration 0.1 --wait-nodes 0.5 --lcm-url '" + kNamespaceUrl + "'";
  const ToolResult alone = RunInNetworkNamespace(sim, 60);
  EXPECT_EQ(1, alone.exit_code) << alone.stderr_text;
  EXPECT_THAT(alone.stderr_text, HasSubstr("formation_sim: no heartbeat from robots 1, 2, 3 within 0.5 s"));
  EXPECT_THAT(alone.stderr_text, HasSubstr("--allow-missing-nodes"));
  // Allowed: the run goes ahead without them (and ends: 2 ticks).
  const ToolResult allowed = RunInNetworkNamespace(sim + " --allow-missing-nodes", 120);
  EXPECT_EQ(0, allowed.exit_code) << allowed.stderr_text;
  EXPECT_THAT(allowed.stderr_text, HasSubstr("starting without them"));
}

TEST(MultiProcess, AKilledFollowerIsNoticedWithinOneAndAHalfSeconds) {
  if (!CanMakeNetworkNamespace()) GTEST_SKIP() << kNoNetworkNamespace;
  const std::string dir = MakeTempDir();
  const std::string log = dir + "/run.lcm";
  // R2's node is killed (SIGKILL: no goodbye heartbeat) 2 s of wall time
  // after the run started (every node heard: the simulator says so on
  // stderr), however long the nodes took to come up on this machine; the
  // simulator runs on without it.
  const std::string sim_err = dir + "/sim.err";
  const std::string script = Node(1, dir) + Node(2, dir) + Node(3, dir) + Sim(kKillRunSeconds, log) + " 2> " +
                             sim_err + " & sim=$!; " + UntilInFile(sim_err, " robots, ", "sim", 300) +
                             "sleep 2; kill -9 $node2; wait $sim; status=$?; cat " + sim_err + " >&2; " +
                             WaitForNodes({1, 2, 3}, dir) + "exit $status";
  const ToolResult result = RunInNetworkNamespace(script, 600);
  ASSERT_EQ(0, result.exit_code) << result.stderr_text;
  ExpectNoSanitizerReport("formation_sim", result.stderr_text);
  EXPECT_EQ(128 + 9, ReadNode(2, dir).exit_code) << "R2's node was to be killed by SIGKILL";
  NodeOutcome three;
  for (int robot : {1, 3}) {
    const NodeOutcome node = ReadNode(robot, dir);
    EXPECT_EQ(0, node.exit_code) << "R" << robot << "'s node:\n" << node.stderr_text;
    ExpectNoSanitizerReport("R" + std::to_string(robot) + "'s node", node.stderr_text);
    if (robot == 3) three = node;
  }
  EXPECT_THAT(result.stderr_text, HasSubstr("simulator: R2 lost: no heartbeat for"));
  EXPECT_THAT(result.stderr_text, HasSubstr("lost robots: 2"));
  const LoggedRun run = ReadLog(log);
  ASSERT_GT(run.last_event_us.count("R2.HEARTBEAT"), 0u);
  // Event times are simulated time (log_recorder.h): they order the events,
  // and R3's node says how long, in wall time, R2 had been silent.
  const int64_t last_heartbeat = run.last_event_us.at("R2.HEARTBEAT");
  // R3 drops R2 as a leader: its next mode follows R1 alone, and says why.
  const LoggedMode* noticed = nullptr;
  ASSERT_GT(run.mode_events.count(3), 0u);
  for (const LoggedMode& m : run.mode_events.at(3)) {
    if (m.event_us >= last_heartbeat && m.mode.guard.find("R2 lost") != std::string::npos) {
      noticed = &m;
      break;
    }
  }
  ASSERT_NE(nullptr, noticed) << "R3 never said that R2 was lost";
  EXPECT_EQ("SB13C", noticed->mode.mode);
  const std::string notice = "R2 lost: no heartbeat for ";
  const size_t at = three.stderr_text.find(notice);
  ASSERT_NE(std::string::npos, at) << "R3's node never said that R2 was lost:\n" << three.stderr_text;
  const double delay_s = std::atof(three.stderr_text.c_str() + at + notice.size());
  std::printf("R2 killed: R3 noticed %.1f s after R2's last heartbeat (%s)\n", delay_s, noticed->mode.guard.c_str());
  EXPECT_GT(delay_s, 0.0);
  EXPECT_LE(delay_s, 1.5);
  // And goes on safely: R1 and R3 keep moving, nothing touches anything.
  ASSERT_FALSE(run.truth.empty());
  const int64_t last_tick = run.truth.rbegin()->first;
  EXPECT_EQ(kKillRunSeconds * 20, last_tick);
  const auto& end = run.truth.at(last_tick);
  EXPECT_GT(end.at(1).x - run.truth.begin()->second.at(1).x, 3.0);  // R1 drove its path
  EXPECT_LT(std::hypot(end.at(3).x - end.at(1).x, end.at(3).y - end.at(1).y), 2.0);  // R3 still with R1
  EXPECT_EQ(0, ContactTicks(run)) << "ticks with a truck touching something";
}

}  // namespace
}  // namespace omniform::testing
