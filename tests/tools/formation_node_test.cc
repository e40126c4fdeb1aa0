// formation_node's contract: exit codes, error messages, clean shutdown on
// SIGINT/SIGTERM within 1 s with the log flushed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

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

TEST_P(FormationNodeSignal, StopsWithinOneSecondFlushesTheLogAndExitsZero) {
  const std::string log = MakeTempDir() + "/run.lcm";
  const ToolResult result =
      RunTool({kNode, "--robot", "2", kConfig, "--clock", "wall", "--log", log}, 1.2, GetParam());
  EXPECT_EQ(0, result.exit_code) << result.stderr_text;
  EXPECT_GE(result.seconds_after_signal, 0.0);
  EXPECT_LT(result.seconds_after_signal, 1.0) << result.stderr_text;
  EXPECT_THAT(result.stderr_text, HasSubstr(GetParam() == SIGINT ? "SIGINT" : "SIGTERM"));
  const LogSummary summary = ReadLog(log);
  // A heartbeat at start, two a second, and the last one, sent while stopping.
  EXPECT_GE(summary.events, 3);
  EXPECT_EQ(std::set<std::string>{"R2.HEARTBEAT"}, summary.channels);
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
