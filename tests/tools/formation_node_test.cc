// formation_node's contract: exit codes, error messages, clean shutdown on
// SIGINT/SIGTERM, promptly, with the log flushed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <set>

#include "omniform/messages/guarded_decode.h"
#include "omniform/messages/messages.h"
#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

using ::testing::HasSubstr;

const std::string kNode = std::string(OMNIFORM_BINARY_DIR) + "/formation_node";
const std::string kConfig = std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml";

struct LogSummary {
  int events = 0;
  std::set<std::string> channels;
  int stopping_heartbeats = 0;
};

LogSummary ReadLog(const std::string& path) {
  LogSummary summary;
  lcm::LogFile log(path, "r");
  if (!log.good()) return summary;
  while (const lcm::LogEvent* event = log.readNextEvent()) {
    ++summary.events;
    summary.channels.insert(event->channel);
    omniform_msgs::heartbeat_t beat;
    if (messages::GuardedDecode(event->data, static_cast<size_t>(event->datalen), &beat) ==
            messages::DecodeStatus::kOk &&
        beat.state == omniform_msgs::heartbeat_t::STATE_STOPPING) {
      ++summary.stopping_heartbeats;
    }
  }
  return summary;
}

class FormationNodeSignal : public ::testing::TestWithParam<int> {};

// The stop is an event — the process exits — waited for with a generous
// bound: 5 s tells "stops on the signal" from "runs on until killed" (30 s,
// RunTool's limit, with no --duration here) or a join that hangs, without
// failing because a loaded 2-core machine took more than a second to join
// the node's threads and flush its log.
TEST_P(FormationNodeSignal, StopsOnTheSignalFlushesTheLogAndExitsZero) {
  const std::string log = MakeTempDir() + "/run.lcm";
  const ToolResult result =
      RunTool({kNode, "--robot", "2", kConfig, "--clock", "wall", "--log", log}, 2.5, GetParam());
  EXPECT_EQ(0, result.exit_code) << result.stderr_text;
  EXPECT_GE(result.seconds_after_signal, 0.0);
  EXPECT_LT(result.seconds_after_signal, 5.0) << result.stderr_text;
  std::printf("[ figures  ] stopped %.3f s after the signal\n", result.seconds_after_signal);
  EXPECT_THAT(result.stderr_text, HasSubstr(GetParam() == SIGINT ? "SIGINT" : "SIGTERM"));
  const LogSummary summary = ReadLog(log);
  // A heartbeat at start, four a second, and the last one, sent while
  // stopping. (With no simulator, nothing else has anything to say.)
  EXPECT_GE(summary.events, 3);
  EXPECT_EQ(1u, summary.channels.count("R2.HEARTBEAT"));
  EXPECT_THAT(result.stderr_text, HasSubstr("follower_controller_2"));
  EXPECT_EQ(1, summary.stopping_heartbeats);
}

INSTANTIATE_TEST_SUITE_P(Signals, FormationNodeSignal, ::testing::Values(SIGINT, SIGTERM));

TEST(FormationNode, DurationEndsTheRunWithExitZero) {
  const ToolResult result = RunTool({kNode, "--robot", "1", kConfig, "--duration", "0.3", "--quiet"});
  EXPECT_EQ(0, result.exit_code) << result.stderr_text;
  EXPECT_EQ("", result.stderr_text);
}

TEST(FormationNode, MissingConfigFileExitsTwoNamingIt) {
  const ToolResult result = RunTool({kNode, "--robot", "1", "/nonexistent/x.yaml"});
  EXPECT_EQ(2, result.exit_code);
  EXPECT_THAT(result.stderr_text, HasSubstr("/nonexistent/x.yaml"));
}

TEST(FormationNode, UnknownConfigKeyExitsTwoNamingTheKey) {
  const std::string dir = MakeTempDir();
  std::ifstream in(kConfig);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("  k2: 1.0"), 9, "  kk2: 1.0");
  std::ofstream(dir + "/typo.yaml") << text;
  const ToolResult result = RunTool({kNode, "--robot", "1", dir + "/typo.yaml"});
  EXPECT_EQ(2, result.exit_code);
  EXPECT_THAT(result.stderr_text, HasSubstr("typo.yaml"));
  EXPECT_THAT(result.stderr_text, HasSubstr("gains.kk2"));
}

// One broken config per kind of mistake: each exits 2 with one line naming
// the file, the key path and what was expected.
struct ConfigMistake {
  const char* name;
  const char* replace;
  const char* with;
  const char* key_path;   // expected in the message
  const char* expected;   // expected in the message
};

class FormationNodeConfigError : public ::testing::TestWithParam<ConfigMistake> {};

TEST_P(FormationNodeConfigError, ExitsTwoWithOneLineNamingFileAndKey) {
  const ConfigMistake& mistake = GetParam();
  std::ifstream in(kConfig);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = text.find(mistake.replace);
  ASSERT_NE(std::string::npos, at) << mistake.replace;
  text.replace(at, std::string(mistake.replace).size(), mistake.with);
  const std::string path = MakeTempDir() + "/" + mistake.name + ".yaml";
  std::ofstream(path) << text;
  const ToolResult result = RunTool({kNode, "--robot", "1", path});
  EXPECT_EQ(2, result.exit_code) << result.stderr_text;
  EXPECT_THAT(result.stderr_text, HasSubstr(path));
  EXPECT_THAT(result.stderr_text, HasSubstr(mistake.key_path));
  EXPECT_THAT(result.stderr_text, HasSubstr(mistake.expected));
  EXPECT_EQ(1, std::count(result.stderr_text.begin(), result.stderr_text.end(), '\n'))
      << result.stderr_text;
}

INSTANTIATE_TEST_SUITE_P(
    Mistakes, FormationNodeConfigError,
    ::testing::Values(
        ConfigMistake{"syntax", "gains:\n  k1: 1.0", "gains:\n  k1: [1.0", "line", "syntax"},
        ConfigMistake{"missing_key", "{type: line, length_m: 1.5, speed_mps: 0.3}",
                      "{type: line, length_m: 1.5}", "leader.segments[0].speed_mps", "required"},
        ConfigMistake{"unknown_key", "  k2: 1.0", "  kk2: 1.0", "gains.kk2", "unknown key"},
        ConfigMistake{"wrong_type", "  r2_m: 3.0", "  r2_m: far", "switching.r2_m", "expected a number"},
        ConfigMistake{"out_of_range", "  k1: 1.0", "  k1: -1.0", "gains.k1", "expected"},
        ConfigMistake{"semantic", "  r1_m: 1.5", "  r1_m: 3.5", "switching.r1_m", "r1_m < r2_m"}),
    [](const ::testing::TestParamInfo<ConfigMistake>& param_info) { return std::string(param_info.param.name); });

TEST(FormationNode, BadArgumentsExitTwo) {
  EXPECT_EQ(2, RunTool({kNode, "--robot", "4", kConfig}).exit_code);  // the scenario has 3
  EXPECT_EQ(2, RunTool({kNode, kConfig}).exit_code);                  // no --robot
  EXPECT_EQ(2, RunTool({kNode, "--robot", "1"}).exit_code);            // no config
  EXPECT_EQ(2, RunTool({kNode, "--robot", "1", kConfig, "--frobnicate"}).exit_code);
  EXPECT_EQ(2, RunTool({kNode, "--robot", "1", kConfig, "--clock", "sundial"}).exit_code);
  const ToolResult bad_url = RunTool({kNode, "--robot", "1", kConfig, "--lcm-url", "carrier-pigeon://"});
  EXPECT_EQ(2, bad_url.exit_code);
  EXPECT_THAT(bad_url.stderr_text, HasSubstr("carrier-pigeon://"));
  const ToolResult bad_log = RunTool({kNode, "--robot", "1", kConfig, "--log", "/nonexistent/dir/x.lcm"});
  EXPECT_EQ(2, bad_log.exit_code);
  EXPECT_THAT(bad_log.stderr_text, HasSubstr("/nonexistent/dir/x.lcm"));
}

TEST(FormationNode, HelpExitsZero) {
  const ToolResult result = RunTool({kNode, "--help"});
  EXPECT_EQ(0, result.exit_code);
}

}  // namespace
}  // namespace omniform::testing
