// Every tool's JSON (DESIGN.md "Command-line tools", written by the one
// JsonWriter of report/json_writer.h) read by the strict RFC 8259 parser of
// report/strict_json.h, with the keys its consumers rely on and their types:
// formation_sim --metrics, formation_report --json, formation_replay --json,
// formation_sweep's sweep.json and formation_bench --json, which records the
// commit and the machine it ran on.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "report/strict_json.h"
#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

const std::string kBinary = OMNIFORM_BINARY_DIR;
const std::string kSource = OMNIFORM_SOURCE_DIR;
const std::string kSwitching = kSource + "/configs/paper_switching.yaml";
// Generous: the runs are short but every assertion is on content, none on time.
constexpr double kToolTimeoutS = 600;

/// The file parsed strictly; a failure names the file and where it is not JSON.
JsonValue ReadStrictJson(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << path << " was not written";
  std::stringstream text;
  text << in.rdbuf();
  JsonValue value;
  std::string error;
  EXPECT_TRUE(ParseStrictJson(text.str(), &value, &error)) << path << " is not JSON: " << error;
  return value;
}

/// Member `key` of `object` has `type` (and a failure names both).
::testing::AssertionResult HasMember(const JsonValue& object, const std::string& key, JsonValue::Type type) {
  const JsonValue* member = object.Find(key);
  if (member == nullptr) return ::testing::AssertionFailure() << "no \"" << key << "\"";
  if (member->type != type) {
    return ::testing::AssertionFailure() << "\"" << key << "\" has type " << static_cast<int>(member->type)
                                         << ", expected " << static_cast<int>(type);
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult HasInteger(const JsonValue& object, const std::string& key) {
  ::testing::AssertionResult number = HasMember(object, key, JsonValue::Type::kNumber);
  if (!number) return number;
  if (!object.Find(key)->IsInteger()) {
    return ::testing::AssertionFailure() << "\"" << key << "\" = " << object.Find(key)->number_text
                                         << " is not an integer";
  }
  return ::testing::AssertionSuccess();
}

using Type = JsonValue::Type;

/// The metrics contract (DESIGN.md "Contract of the tools"): its booleans are JSON booleans.
void ExpectMetricsJson(const JsonValue& metrics, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_EQ(metrics.type, Type::kObject);
  EXPECT_TRUE(HasMember(metrics, "scenario", Type::kString));
  EXPECT_TRUE(HasMember(metrics, "duration_s", Type::kNumber));
  EXPECT_TRUE(HasMember(metrics, "success", Type::kBool));
  EXPECT_TRUE(HasMember(metrics, "verdict", Type::kString));
  ASSERT_TRUE(HasMember(metrics, "robots", Type::kArray));
  ASSERT_EQ(metrics.Find("robots")->items.size(), 3u);
  for (const JsonValue& robot : metrics.Find("robots")->items) {
    EXPECT_TRUE(HasInteger(robot, "id"));
    if (robot.Find("fault_recovered") != nullptr) {
      EXPECT_TRUE(HasMember(robot, "fault_recovered", Type::kBool));
    }
  }
  EXPECT_TRUE(HasInteger(*metrics.Find("frames"), "rendered"));
}

// One short lockstep run of the paper's scenario, logged, with its metrics.
class ToolsJson : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(MakeTempDir());
    const ToolResult sim = RunTool({kBinary + "/formation_sim", "--inproc", kSwitching, "--duration", "1.5",
                                    "--quiet", "--log", *dir_ + "/run.lcm", "--metrics", *dir_ + "/metrics.json"},
                                   -1, 0, kToolTimeoutS);
    ASSERT_EQ(sim.exit_code, 0) << sim.stderr_text;
  }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(*dir_);
    delete dir_;
  }
  static std::string* dir_;
};
std::string* ToolsJson::dir_ = nullptr;

TEST_F(ToolsJson, FormationSimMetricsAndFormationReportJson) {
  ExpectMetricsJson(ReadStrictJson(*dir_ + "/metrics.json"), "formation_sim --metrics");
  const ToolResult report = RunTool({kBinary + "/formation_report", *dir_ + "/run.lcm", "--json",
                                     *dir_ + "/report.json", "--quiet"},
                                    -1, 0, kToolTimeoutS);
  ASSERT_EQ(report.exit_code, 0) << report.stderr_text;
  ExpectMetricsJson(ReadStrictJson(*dir_ + "/report.json"), "formation_report --json");
}

TEST_F(ToolsJson, FormationReplayJson) {
  const std::string json = *dir_ + "/replay.json";
  const ToolResult replay =
      RunTool({kBinary + "/formation_replay", *dir_ + "/run.lcm", "--json", json, "--quiet"}, -1, 0, kToolTimeoutS);
  ASSERT_EQ(replay.exit_code, 0) << replay.stderr_text;
  const JsonValue summary = ReadStrictJson(json);
  ASSERT_EQ(summary.type, Type::kObject);
  EXPECT_TRUE(HasMember(summary, "identical", Type::kBool));
  EXPECT_TRUE(summary.Find("identical") != nullptr && summary.Find("identical")->boolean);
  EXPECT_TRUE(HasMember(summary, "log_complete", Type::kBool));
  EXPECT_TRUE(HasInteger(summary, "ticks_replayed"));
  EXPECT_TRUE(HasInteger(summary, "first_open_tick"));
  EXPECT_TRUE(HasMember(summary, "wall_s", Type::kNumber));
  EXPECT_TRUE(HasMember(summary, "log_problems", Type::kArray));
  ASSERT_TRUE(HasMember(summary, "channels", Type::kArray));
  EXPECT_FALSE(summary.Find("channels")->items.empty());
  for (const JsonValue& channel : summary.Find("channels")->items) {
    EXPECT_TRUE(HasMember(channel, "channel", Type::kString));
    EXPECT_TRUE(HasInteger(channel, "compared"));
  }
}

TEST(ToolsJsonSweep, SweepJson) {
  const std::string out = MakeTempDir();
  const ToolResult sweep = RunTool({kBinary + "/formation_sweep", kSource + "/configs/paper_leader_following.yaml",
                                    "--seeds", "1", "--duration", "1.5", "--jobs", "1", "--out", out},
                                   -1, 0, kToolTimeoutS);
  ASSERT_EQ(sweep.exit_code, 0) << sweep.stderr_text;
  const JsonValue results = ReadStrictJson(out + "/sweep.json");
  ASSERT_EQ(results.type, Type::kObject);
  EXPECT_TRUE(HasMember(results, "scenario", Type::kString));
  EXPECT_TRUE(HasMember(results, "success_fraction", Type::kNumber));
  ASSERT_TRUE(HasMember(results, "runs", Type::kArray));
  ASSERT_EQ(results.Find("runs")->items.size(), 1u);
  const JsonValue& run = results.Find("runs")->items[0];
  EXPECT_TRUE(HasInteger(run, "seed"));
  EXPECT_TRUE(HasMember(run, "ran", Type::kBool));
  EXPECT_TRUE(HasMember(run, "success", Type::kBool));
  EXPECT_TRUE(HasMember(run, "R2_final_separation_error_pct", Type::kNumber));
  std::filesystem::remove_all(out);
}

/// The first "model name" of /proc/cpuinfo, "unknown" without one.
std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) != 0) continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const size_t start = line.find_first_not_of(" \t", colon + 1);
    return start == std::string::npos ? std::string("unknown") : line.substr(start);
  }
  return "unknown";
}

/// Whether `hash` names a commit of the source tree's repository (nullopt: no git here).
std::optional<bool> IsCommitOfTheSource(const std::string& hash) {
  const std::string probe = "git -C '" + kSource + "' rev-parse --git-dir >/dev/null 2>&1";
  if (std::system(probe.c_str()) != 0) return std::nullopt;
  const std::string command = "git -C '" + kSource + "' cat-file -e '" + hash + "^{commit}' >/dev/null 2>&1";
  return std::system(command.c_str()) == 0;
}

TEST(ToolsJsonBench, BenchJsonWithTheCommitAndTheMachine) {
  // The nodes group's unit text says "the simulator's pool": an apostrophe.
  const std::string out = MakeTempDir();
  const std::string json = out + "/bench.json";
  const ToolResult bench = RunTool({kBinary + "/formation_bench", "--only", "nodes", "--json", json}, -1, 0,
                                   kToolTimeoutS);
  ASSERT_EQ(bench.exit_code, 0) << bench.stderr_text;
  const JsonValue results = ReadStrictJson(json);
  ASSERT_EQ(results.type, Type::kObject);

  ASSERT_TRUE(HasMember(results, "commit", Type::kString));
  const std::string commit = results.Find("commit")->text;
  std::smatch match;
  const std::optional<bool> is_commit = IsCommitOfTheSource("HEAD");
  if (is_commit.value_or(false)) {
    // git describe --always --dirty: [TAG-N-g]HASH[-dirty].
    ASSERT_TRUE(std::regex_match(commit, match, std::regex("(?:.*-g)?([0-9a-f]{7,40})(-dirty)?"))) << commit;
    EXPECT_TRUE(IsCommitOfTheSource(match[1]).value_or(false)) << commit << " is no commit of " << kSource;
  } else {
    EXPECT_FALSE(commit.empty());
  }

  ASSERT_TRUE(HasMember(results, "machine", Type::kObject));
  const JsonValue& machine = *results.Find("machine");
  ASSERT_TRUE(HasInteger(machine, "cores"));
  EXPECT_EQ(machine.Find("cores")->number, static_cast<double>(std::thread::hardware_concurrency()));
  ASSERT_TRUE(HasMember(machine, "cpu_model", Type::kString));
  EXPECT_EQ(machine.Find("cpu_model")->text, CpuModel());

  ASSERT_TRUE(HasMember(results, "benchmarks", Type::kArray));
  const auto& benchmarks = results.Find("benchmarks")->items;
  ASSERT_FALSE(benchmarks.empty());
  bool apostrophe = false;
  for (const JsonValue& b : benchmarks) {
    ASSERT_TRUE(HasMember(b, "name", Type::kString));
    SCOPED_TRACE(b.Find("name")->text);
    for (const char* key : {"ours_us", "peer_us", "ratio"}) EXPECT_TRUE(HasMember(b, key, Type::kNumber)) << key;
    EXPECT_TRUE(HasMember(b, "peer", Type::kString));
    ASSERT_TRUE(HasMember(b, "unit", Type::kString));
    apostrophe = apostrophe || b.Find("unit")->text.find("simulator's") != std::string::npos;
    const double ours = b.Find("ours_us")->number, peer = b.Find("peer_us")->number;
    if (ours > 0) {
      EXPECT_NEAR(b.Find("ratio")->number, peer / ours, 1e-9 * peer / ours);
    }
  }
  EXPECT_TRUE(apostrophe) << "no unit text with an apostrophe: the check of its escape did not happen";
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace omniform::testing
