// run.threads (DESIGN.md "Live objects"): the paper's switching scenario in
// lockstep, every node in one process, with the robots' agents on threads of
// their own and on a pool of two workers and of one: the same run, message
// for message and metric for metric. Plus the selection's errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "omniform/messages/guarded_decode.h"
#include "omniform/messages/messages.h"
#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

using ::testing::HasSubstr;

const std::string kSim = std::string(OMNIFORM_BINARY_DIR) + "/formation_sim";
const std::string kNode = std::string(OMNIFORM_BINARY_DIR) + "/formation_node";
const std::string kConfig = std::string(OMNIFORM_SOURCE_DIR) + "/configs/paper_switching.yaml";

std::string TempDir() {
  char pattern[] = "/tmp/omniform_pool_XXXXXX";
  const char* dir = mkdtemp(pattern);
  return dir == nullptr ? std::string("/tmp") : std::string(dir);
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Every channel's messages, in the order they were logged, as bytes; but
/// the heartbeats (wall time) and SIM.RUN_INFO (the command line), and
/// SIM.CLOCK with its real-time factor (wall time) zeroed.
std::map<std::string, std::vector<std::string>> ChannelsOf(const std::string& log_path) {
  std::map<std::string, std::vector<std::string>> channels;
  lcm::LogFile log(log_path, "r");
  EXPECT_TRUE(log.good()) << log_path;
  if (!log.good()) return channels;
  while (const lcm::LogEvent* event = log.readNextEvent()) {
    const std::string& channel = event->channel;
    if (channel == "SIM.RUN_INFO" || channel.find(".HEARTBEAT") != std::string::npos) continue;
    std::string bytes(static_cast<const char*>(event->data), static_cast<size_t>(event->datalen));
    if (channel == messages::kSimClockChannel) {
      omniform_msgs::sim_clock_t tick;
      EXPECT_EQ(messages::DecodeStatus::kOk, messages::GuardedDecode(event->data, bytes.size(), &tick));
      tick.real_time_factor = 0;
      bytes.assign(static_cast<size_t>(tick.getEncodedSize()), '\0');
      tick.encode(bytes.data(), 0, tick.getEncodedSize());
    }
    channels[channel].push_back(std::move(bytes));
  }
  return channels;
}

/// The metrics JSON without its one wall-time line.
std::string MetricsWithoutRealTimeFactor(const std::string& path) {
  std::istringstream in(ReadText(path));
  std::string line, kept;
  while (std::getline(in, line)) {
    if (line.find("\"real_time_factor\"") == std::string::npos) kept += line + "\n";
  }
  return kept;
}

struct RunOutput {
  std::map<std::string, std::vector<std::string>> channels;
  std::string metrics;
  std::string stderr_text;
};

RunOutput RunScenario(const std::string& dir, const std::string& label, const std::vector<std::string>& thread_args) {
  const std::string log = dir + "/" + label + ".lcm";
  const std::string metrics = dir + "/" + label + ".json";
  std::vector<std::string> args{kSim,    kConfig, "--inproc", "--duration", "6",       "--log",
                                log,     "--log-frames",      "none",       "--metrics", metrics};
  args.insert(args.end(), thread_args.begin(), thread_args.end());
  const ToolResult result = RunTool(args, -1, 0, 600);
  EXPECT_EQ(0, result.exit_code) << label << ": " << result.stderr_text;
  return RunOutput{ChannelsOf(log), MetricsWithoutRealTimeFactor(metrics), result.stderr_text};
}

TEST(PoolClosedLoop, ThePoolRunsTheSameLockstepRunBitForBit) {
  const std::string dir = TempDir();
  const RunOutput per_agent = RunScenario(dir, "per_agent", {"--threads", "per_agent"});
  const RunOutput pool = RunScenario(dir, "pool", {"--threads", "pool", "--pool-threads", "2"});
  const RunOutput one = RunScenario(dir, "pool1", {"--threads", "pool", "--pool-threads", "1"});
  EXPECT_THAT(per_agent.stderr_text, ::testing::Not(HasSubstr("on a pool")));
  EXPECT_THAT(pool.stderr_text, HasSubstr("their agents on a pool of 2 threads"));
  EXPECT_THAT(one.stderr_text, HasSubstr("their agents on a pool of 1 threads"));
  for (const RunOutput* run : {&per_agent, &pool, &one}) {
    EXPECT_THAT(run->stderr_text, HasSubstr("stopped (finished) at t = 6.00 s: 120 ticks"));
    EXPECT_THAT(run->stderr_text, HasSubstr(" 0 missed commands"));
    EXPECT_THAT(run->stderr_text, HasSubstr(" 0 handler errors"));
  }
  // The run is not empty: every robot's perception, estimates and commands.
  for (const char* channel : {"R1.CMD", "R2.CMD", "R3.CMD", "R2.DETECTIONS", "R3.LEADER_ESTIMATE", "R3.MODE",
                              "TEAM.FORMATION", "R1.POSE_TRUTH"}) {
    ASSERT_GT(per_agent.channels.count(channel), 0u) << channel;
  }
  EXPECT_EQ(120u, per_agent.channels.at("R2.CMD").size());
  ASSERT_FALSE(per_agent.metrics.empty());
  // Bit for bit: the same channels, each with the same messages in the same order.
  for (const auto& [label, run] : std::map<std::string, const RunOutput*>{{"pool of 2", &pool}, {"pool of 1", &one}}) {
    SCOPED_TRACE(label);
    EXPECT_EQ(per_agent.metrics, run->metrics);
    ASSERT_EQ(per_agent.channels.size(), run->channels.size());
    for (const auto& [channel, messages] : per_agent.channels) {
      ASSERT_EQ(1u, run->channels.count(channel)) << channel;
      const std::vector<std::string>& other = run->channels.at(channel);
      ASSERT_EQ(messages.size(), other.size()) << channel;
      for (size_t k = 0; k < messages.size(); ++k) {
        ASSERT_EQ(messages[k], other[k]) << channel << " message " << k << " differs";
      }
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(PoolClosedLoop, BadThreadSelectionsAreRefusedByName) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{kSim, kConfig, "--inproc", "--threads", "fibers"}, "formation_sim: --threads fibers: expected per_agent or pool"},
      {{kSim, kConfig, "--inproc", "--threads", "pool", "--pool-threads", "0"},
       "formation_sim: --pool-threads 0: expected an integer in 1..1024"},
      {{kSim, kConfig, "--inproc", "--threads", "pool", "--pool-threads", "2x"},
       "formation_sim: --pool-threads 2x: expected an integer in 1..1024"},
      {{kNode, "--robot", "2", kConfig, "--threads", "green"},
       "formation_node: --threads green: expected per_agent or pool"},
      {{kNode, "--robot", "2", kConfig, "--pool-threads", "5000"},
       "formation_node: --pool-threads 5000: expected an integer in 1..1024"},
  };
  for (const auto& [args, message] : cases) {
    const ToolResult result = RunTool(args);
    EXPECT_EQ(2, result.exit_code) << message << "\n" << result.stderr_text;
    EXPECT_THAT(result.stderr_text, HasSubstr(message));
  }
  // In the config: the key's path and what was expected.
  const std::string dir = TempDir();
  const std::string text = ReadText(kConfig);
  const std::string anchor = "  lockstep_deadline_s: 1.0\n";
  ASSERT_NE(std::string::npos, text.find(anchor));
  const std::vector<std::pair<std::string, std::string>> keys = {
      {"  threads: fibers\n", "run.threads: expected one of per_agent|pool, got \"fibers\""},
      {"  threads: pool\n  pool_threads: 0\n", "run.pool_threads: expected an integer in [1, 1024], got 0"},
      {"  threads: pool\n  pool_threads: 2.5\n", "run.pool_threads"},
  };
  for (const auto& [lines, key] : keys) {
    std::string changed = text;
    changed.replace(changed.find(anchor), anchor.size(), anchor + lines);
    const std::string path = dir + "/bad.yaml";
    std::ofstream(path) << changed;
    const ToolResult result = RunTool({kSim, path, "--inproc", "--duration", "1"});
    EXPECT_EQ(2, result.exit_code) << lines << result.stderr_text;
    EXPECT_THAT(result.stderr_text, HasSubstr(key)) << lines;
  }
  // A good one in the config is taken (and a short run goes through).
  std::string good = text;
  good.replace(good.find(anchor), anchor.size(), anchor + "  threads: pool\n  pool_threads: 3\n");
  std::ofstream(dir + "/good.yaml") << good;
  const ToolResult result = RunTool({kSim, dir + "/good.yaml", "--inproc", "--duration", "0.5"}, -1, 0, 300);
  EXPECT_EQ(0, result.exit_code) << result.stderr_text;
  EXPECT_THAT(result.stderr_text, HasSubstr("their agents on a pool of 3 threads"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace omniform::testing
