// The distributed deployment at scale (docs/DESIGN.md "Processes and data
// flow"): ten formation_node processes and formation_sim over udpm://, in a
// private network namespace of the test's own (network_namespace.h), on
// configs/team10_geometric.yaml: geometric sensing ("Geometric sensing": the
// simulator publishes every robot's detections and obstacle reading, no
// frame travels), lockstep.
//
// What "the same as in-process" means, and why it is exact. A lockstep run
// is deterministic for a given seed (DESIGN.md "Time"): the simulator steps
// once every command of tick k is in, each agent answers tick k from the
// inputs of tick k, whatever order they came in, and the sensor's draws are
// counter-based on (seed, robot, tick). Over udpm:// the rendered pipeline
// sees JPEG frames instead of raw ones, so its run differs from the
// in-process one; with geometric sensing nothing that travels is encoded
// lossily, so the eleven processes run the in-process run itself. The test
// asserts it bit for bit: every robot's command of every tick (its encoded
// R<i>.CMD) is the in-process one, and so is every metric of the report
// (success, verdict, collisions, each follower's errors, …: the same
// numbers as written), but real_time_factor, which is wall time. Wall time
// enters this run in two places, both asserted absent: a command that
// misses its deadline (lockstep_deadline_s) and a teammate whose heartbeat
// stops (teammate_lost_after_s). Measured: identical in every run.
//
// How the outcome is observed. The metrics are formation_sim's --metrics
// (the report's metrics, as formation_report --json computes them from a
// log), whose subscriptions are one per channel. The simulator's --log of
// every channel must be whole too: with LCM's default of 30 messages waiting
// per subscription, the recorder's one subscription for all channels lost
// some 2 % of the messages (141 commands of 6 000) while it counted none
// dropped (agents::Bus now raises the limit). The simulator starts first and the nodes
// once it waits for them: R1's coordinator publishes the initial
// TEAM.FORMATION when its node starts, and a simulator not yet listening
// misses it (its report then counts the first switches, at t = 0.1 s, as
// at a formation change).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "omniform/messages/guarded_decode.h"
#include "omniform/messages/messages.h"
#include "report/strict_json.h"
#include "tools/network_namespace.h"
#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

const std::string kBin = std::string(OMNIFORM_BINARY_DIR);
const std::string kConfig = std::string(OMNIFORM_SOURCE_DIR) + "/configs/team10_geometric.yaml";
constexpr int kRobots = 10;

// tests/tools/CMakeLists.txt gives this text to ctest as
// SKIP_REGULAR_EXPRESSION: a skipped run reads "Skipped", not "Passed".
const char* kNoNetworkNamespace =
    "multiprocess_scale_test: unshare -n is not permitted here: no private network namespace";

// Under ThreadSanitizer eleven processes run at a tenth of real time: a
// third of the run, so that the bounds below hold.
#if defined(__SANITIZE_THREAD__)
constexpr int kRunSeconds = 10;
#else
constexpr int kRunSeconds = 30;  // the config's run.duration_s
#endif

// Only the commands: one subscription of ten messages a tick.
const char* kCommandChannels = "^R[0-9]+\\.CMD$";

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Every command of a log, by (robot, tick), as encoded; `duplicates` counts
// a (robot, tick) logged twice.
struct LoggedCommands {
  std::map<std::pair<int, int64_t>, std::vector<uint8_t>> encoded;
  int duplicates = 0;
  int pose_truths = 0;  // R<i>.POSE_TRUTH events of the same log
};

LoggedCommands ReadCommands(const std::string& path) {
  LoggedCommands commands;
  lcm::LogFile log(path, "r");
  EXPECT_TRUE(log.good()) << "cannot read " << path;
  if (!log.good()) return commands;
  while (const lcm::LogEvent* event = log.readNextEvent()) {
    const std::string channel = event->channel;
    if (channel.size() < 4 || channel.compare(channel.size() - 4, 4, ".CMD") != 0) {
      if (channel.find(".POSE_TRUTH") != std::string::npos) ++commands.pose_truths;
      continue;
    }
    omniform_msgs::command_t command;
    const auto* data = static_cast<const uint8_t*>(event->data);
    const auto size = static_cast<size_t>(event->datalen);
    if (messages::GuardedDecode(data, size, &command) != messages::DecodeStatus::kOk) {
      ADD_FAILURE() << path << ": " << event->channel << " holds a message that is no command_t";
      continue;
    }
    const bool fresh =
        commands.encoded.emplace(std::make_pair(command.robot, command.tick), std::vector<uint8_t>(data, data + size))
            .second;
    commands.duplicates += fresh ? 0 : 1;
  }
  return commands;
}

std::string Describe(const std::vector<uint8_t>& encoded) {
  omniform_msgs::command_t c;
  if (messages::GuardedDecode(encoded.data(), encoded.size(), &c) != messages::DecodeStatus::kOk) return "?";
  char text[160];
  std::snprintf(text, sizeof text, "v %.17g m/s, omega %.17g rad/s, utime %lld, seq %lld", c.v, c.omega,
                static_cast<long long>(c.utime), static_cast<long long>(c.seq));
  return text;
}

// The metrics JSON as one "path: value" per leaf, the value as written (a
// number's text, exactly); a robot's entry is named by its id ("robots[R3]"),
// a leader-velocity entry by its follower.
void Flatten(const JsonValue& value, const std::string& path, std::map<std::string, std::string>* out) {
  switch (value.type) {
    case JsonValue::Type::kObject:
      for (const auto& [key, member] : value.members) Flatten(member, path.empty() ? key : path + "." + key, out);
      break;
    case JsonValue::Type::kArray:
      for (size_t k = 0; k < value.items.size(); ++k) {
        const JsonValue& item = value.items[k];
        const JsonValue* id = item.Find("id") != nullptr ? item.Find("id") : item.Find("follower");
        Flatten(item, path + "[" + (id != nullptr ? "R" + id->number_text : std::to_string(k)) + "]", out);
      }
      break;
    case JsonValue::Type::kNumber: (*out)[path] = value.number_text; break;
    case JsonValue::Type::kString: (*out)[path] = "\"" + value.text + "\""; break;
    case JsonValue::Type::kBool: (*out)[path] = value.boolean ? "true" : "false"; break;
    case JsonValue::Type::kNull: (*out)[path] = "null"; break;
  }
}

std::map<std::string, std::string> ReadMetrics(const std::string& path, const std::string& who) {
  std::map<std::string, std::string> flat;
  JsonValue root;
  std::string error;
  const std::string text = ReadText(path);
  EXPECT_TRUE(ParseStrictJson(text, &root, &error)) << who << "'s metrics " << path << ": " << error << "\n" << text;
  Flatten(root, "", &flat);
  return flat;
}

// What a run's formation_sim must have said of a clean lockstep run.
void ExpectCleanLockstepRun(const std::string& who, const std::string& stderr_text) {
  EXPECT_THAT(stderr_text, HasSubstr("stopped (finished) at t = " + std::to_string(kRunSeconds) + ".00 s: " +
                                     std::to_string(kRunSeconds * 20) + " ticks"))
      << who << ":\n" << Tail(stderr_text);
  for (const char* clean : {" 0 missed commands", " 0 stale commands", " 0 handler errors"}) {
    EXPECT_THAT(stderr_text, HasSubstr(clean)) << who << ":\n" << Tail(stderr_text);
  }
  EXPECT_THAT(stderr_text, Not(HasSubstr("lost robots"))) << who << ":\n" << Tail(stderr_text);
  ExpectNoSanitizerReport(who, stderr_text);
}

TEST(MultiProcessScale, TenNodesOverUdpmRunTheInProcessRunBitForBit) {
  if (!CanMakeNetworkNamespace()) GTEST_SKIP() << kNoNetworkNamespace;
  const std::string dir = MakeTempDir();
  const std::string duration = std::to_string(kRunSeconds);

  // In one process, over memq://.
  const std::string inproc_metrics = dir + "/inproc.json", inproc_commands = dir + "/inproc_cmd.lcm";
  auto start = std::chrono::steady_clock::now();
  const ToolResult inproc = RunTool({kBin + "/formation_sim", kConfig, "--inproc", "--duration", duration, "--metrics",
                                     inproc_metrics, "--log", inproc_commands, "--log-channels", kCommandChannels},
                                    -1, 0, 120);
  const double inproc_s = SecondsSince(start);
  ASSERT_EQ(0, inproc.exit_code) << "formation_sim --inproc:\n" << Tail(inproc.stderr_text);
  ExpectCleanLockstepRun("formation_sim --inproc", inproc.stderr_text);

  // Eleven processes over udpm://: the simulator, then the nodes once it
  // waits for them (see the top of this file). The simulator is bounded by
  // `timeout`, each node by its --duration; once the simulator has ended,
  // the nodes, which end with the run, get 20 s, then SIGTERM (said on
  // stderr: still_running).
  const std::string metrics = dir + "/multiprocess.json", commands = dir + "/multiprocess_cmd.lcm";
  const std::string sim_err = dir + "/sim.err";
  const std::string still_running = "still running 20 s after formation_sim ended";
  std::vector<int> robots;
  std::string nodes, any_node_alive = "false", stop_nodes;
  for (int robot = 1; robot <= kRobots; ++robot) {
    const std::string pid = "$node" + std::to_string(robot);
    robots.push_back(robot);
    nodes += BackgroundNode(kBin, robot, kConfig, dir);
    any_node_alive += " || kill -0 " + pid + " 2>/dev/null";
    stop_nodes += "kill -0 " + pid + " 2>/dev/null && echo 'formation_node --robot " + std::to_string(robot) + " " +
                  still_running + ": SIGTERM' >&2 && kill " + pid + "; ";
  }
  const std::string script =
      "timeout 240 " + kBin + "/formation_sim " + kConfig + " --duration " + duration + " --lcm-url '" +
      kNamespaceUrl + "' --metrics " + metrics + " --log " + commands + " --log-frames none" +
      " 2>" + sim_err + " & sim=$!; " + UntilInFile(sim_err, "waiting up to", "sim", 60) + nodes +
      "wait $sim; status=$?; n=0; while [ $n -lt 200 ] && { " + any_node_alive +
      "; }; do sleep 0.1; n=$((n+1)); done; " + stop_nodes + WaitForNodes(robots, dir) + "cat " + sim_err +
      " >&2; exit $status";
  start = std::chrono::steady_clock::now();
  const ToolResult distributed = RunInNetworkNamespace(script, 330);
  const double distributed_s = SecondsSince(start);
  std::printf("wall time: in-process %.1f s, %d processes over udpm:// %.1f s (%d s simulated)\n", inproc_s,
              kRobots + 1, distributed_s, kRunSeconds);
  EXPECT_EQ(0, distributed.exit_code) << "formation_sim over udpm://:\n" << Tail(distributed.stderr_text);
  if (distributed.exit_code == 0) {  // else the nodes had no run to end with
    ExpectCleanLockstepRun("formation_sim over udpm://", distributed.stderr_text);
    EXPECT_THAT(distributed.stderr_text, Not(HasSubstr(still_running))) << Tail(distributed.stderr_text);
  }
  for (int robot : robots) {
    const NodeOutcome node = ReadNode(robot, dir);
    const std::string who = "R" + std::to_string(robot) + "'s formation_node";
    EXPECT_EQ(0, node.exit_code) << who << " (exit status as sh saw it):\n" << Tail(node.stderr_text);
    EXPECT_THAT(node.stderr_text, Not(HasSubstr("no heartbeat for"))) << who << ":\n" << Tail(node.stderr_text);
    ExpectNoSanitizerReport(who, node.stderr_text);
  }
  if (distributed.exit_code != 0) return;  // no run to compare

  // Every command, bit for bit.
  const LoggedCommands expected = ReadCommands(inproc_commands);
  const LoggedCommands got = ReadCommands(commands);
  EXPECT_EQ(static_cast<size_t>(kRobots * kRunSeconds * 20), expected.encoded.size())
      << "in-process: every robot answers every tick";
  EXPECT_EQ(expected.encoded.size(), got.encoded.size()) << "commands logged in-process and over udpm://";
  // The simulator's log of every channel over udpm:// is whole: its own
  // POSE_TRUTH of every robot and tick, the last (the run's end) included
  // (Bus: LCM's queue per subscription).
  EXPECT_EQ(kRobots * (kRunSeconds * 20 + 1), got.pose_truths) << "POSE_TRUTH events in the log over udpm://";
  EXPECT_EQ(0, expected.duplicates + got.duplicates) << "a (robot, tick) answered twice";
  int differing = 0;
  std::string first_differences;
  for (const auto& [key, encoded] : expected.encoded) {
    const auto other = got.encoded.find(key);
    if (other != got.encoded.end() && other->second == encoded) continue;
    if (++differing <= 5) {
      first_differences += "R" + std::to_string(key.first) + " tick " + std::to_string(key.second) +
                           ": in-process " + Describe(encoded) + "; over udpm:// " +
                           (other == got.encoded.end() ? "none" : Describe(other->second)) + "\n";
    }
  }
  EXPECT_EQ(0, differing) << "commands (of " << expected.encoded.size()
                          << ") not bit for bit the in-process ones; the first:\n" << first_differences;

  // Every metric, as written, but the wall time's.
  std::map<std::string, std::string> in_one = ReadMetrics(inproc_metrics, "formation_sim --inproc");
  std::map<std::string, std::string> in_eleven = ReadMetrics(metrics, "formation_sim over udpm://");
  ASSERT_FALSE(in_one.empty());
  in_one.erase("real_time_factor");
  in_eleven.erase("real_time_factor");
  std::vector<std::string> differences;
  for (const auto& [key, value] : in_one) {
    const auto other = in_eleven.find(key);
    if (other == in_eleven.end() || other->second != value) {
      differences.push_back(key + ": in-process " + value + ", over udpm:// " +
                            (other == in_eleven.end() ? "absent" : other->second));
    }
  }
  for (const auto& [key, value] : in_eleven) {
    if (in_one.count(key) == 0) differences.push_back(key + ": in-process absent, over udpm:// " + value);
  }
  std::string listed;
  for (size_t k = 0; k < differences.size() && k < 30; ++k) listed += differences[k] + "\n";
  if (differences.size() > 30) listed += "… and " + std::to_string(differences.size() - 30) + " more\n";
  EXPECT_TRUE(differences.empty()) << differences.size() << " of the metrics of the eleven processes are not the "
                                   << "in-process run's:\n" << listed;
  EXPECT_EQ(1u, in_eleven.count("robots[R" + std::to_string(kRobots) + "].id")) << "every robot measured";
  std::printf("verdict: %s; metrics identical: %s\n", in_eleven["verdict"].c_str(),
              differences.empty() ? "yes, every one but real_time_factor" : "no");

  // The scenario's own outcome (both runs, being the same): the lattice
  // holds, nothing touches anything.
  EXPECT_EQ("true", in_one["success"]) << in_one["verdict"];
  EXPECT_EQ("0", in_one["collisions.robot_robot"]);
  EXPECT_EQ("0", in_one["collisions.robot_obstacle"]);
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir);  // kept for a failure's post-mortem
}

}  // namespace
}  // namespace omniform::testing
