// The closed loop over seeds nobody tuned on (rendered frames → extractor →
// estimators → hybrid controller → car-like trucks, all agents in one
// process): formation_sweep of ten seeds of each of the paper's scenarios at
// a reduced duration that still covers the event that makes each hard —
// R3's detour round the box (Figs. 11–12, t ≈ 25–34 s) and the follower's
// 5 s restraint (Figs. 16–17, t = 65–70 s). Each run's verdict is the
// report's (docs/DESIGN.md metrics contract: no collision, every follower's
// final separation error ≤ 5 %, no recovery episode longer than 3 s); the
// success fractions and the error bounds below are asserted over the seeds.
// The full-length sweeps of 50 and 20 seeds are in README.md with their table.
#include <gtest/gtest.h>
#include <opencv2/core/persistence.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "tools/tool_runner.h"

namespace omniform::testing {
namespace {

const std::string kSweep = std::string(OMNIFORM_BINARY_DIR) + "/formation_sweep";
const std::string kConfigs = std::string(OMNIFORM_SOURCE_DIR) + "/configs/";

struct Sweep {
  double success_fraction = 0;
  std::vector<cv::FileNode> runs;
  cv::FileStorage storage;
  /// The values of `key` over the runs that have it.
  std::vector<double> Values(const std::string& key) const {
    std::vector<double> values;
    for (const cv::FileNode& run : runs) {
      if (!run[key].empty()) values.push_back(static_cast<double>(run[key]));
    }
    return values;
  }
};

double Mean(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return v.empty() ? 0 : sum / static_cast<double>(v.size());
}
double Worst(const std::vector<double>& v) { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); }
double Least(const std::vector<double>& v) { return v.empty() ? 0 : *std::min_element(v.begin(), v.end()); }

void RunSweep(const std::string& config, const std::vector<std::string>& extra, Sweep* sweep) {
  const std::string out = MakeTempDir() + "/sweep";
  std::vector<std::string> args{kSweep, kConfigs + config, "--seeds", "10", "--first-seed", "2000", "--out", out};
  args.insert(args.end(), extra.begin(), extra.end());
  const ToolResult result = RunTool(args, -1, 0, 900);
  ASSERT_EQ(0, result.exit_code) << result.stderr_text;
  // The sweep's table, for the test log.
  const std::string& text = result.stderr_text;
  std::fprintf(stderr, "%s\n", text.substr(text.size() > 4000 ? text.size() - 4000 : 0).c_str());
  sweep->storage.open(out + "/sweep.json", cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  ASSERT_TRUE(sweep->storage.isOpened());
  sweep->success_fraction = static_cast<double>(sweep->storage["success_fraction"]);
  const cv::FileNode runs = sweep->storage["runs"];
  ASSERT_EQ(runs.size(), 10u);
  for (int k = 0; k < 10; ++k) sweep->runs.push_back(runs[k]);
  for (const cv::FileNode& run : sweep->runs) {
    EXPECT_EQ(static_cast<int>(run["collisions_robot_robot"]), 0) << "seed " << static_cast<int>(run["seed"]);
    EXPECT_EQ(static_cast<int>(run["collisions_robot_obstacle"]), 0) << "seed " << static_cast<int>(run["seed"]);
  }
  std::filesystem::remove_all(std::filesystem::path(out).parent_path());
}

// Twenty runs of 40-80 simulated seconds at ThreadSanitizer's tenth of real
// time pass any CI budget; the same processes are checked under it by
// formation_sim_test and multiprocess_test.
#if defined(__SANITIZE_THREAD__)
constexpr bool kThreadSanitizer = true;
#else
constexpr bool kThreadSanitizer = false;
#endif
const char* kNotUnderTsan = "closed_loop_sweep_test: too long under ThreadSanitizer";

TEST(ClosedLoopSweep, PaperSwitchingHoldsTheTrianglePastTheBoxOnTenSeeds) {
  if (kThreadSanitizer) GTEST_SKIP() << kNotUnderTsan;
  Sweep sweep;
  RunSweep("paper_switching.yaml", {"--duration", "40"}, &sweep);
  // The target is 98 % of 50 seeds; of 10, at most one may fail.
  EXPECT_GE(sweep.success_fraction, 0.9);
  // R2 keeps SB12C (eqs. 2–3) on the sinusoid: mean and worst seed.
  EXPECT_LT(Mean(sweep.Values("R2_separation_tracking_error_mean_pct")), 2.0);
  EXPECT_LT(Worst(sweep.Values("R2_separation_tracking_error_mean_pct")), 3.0);
  EXPECT_LT(Mean(sweep.Values("R2_bearing_tracking_error_mean_deg")), 4.0);
  EXPECT_LT(Worst(sweep.Values("R2_bearing_tracking_error_mean_deg")), 5.0);
  // R3 keeps S13S23C (eqs. 20–21) and detours round the box in SD23oC: its
  // separations include that planned excursion; its bearing to R2 is not a
  // constraint of SSC (it turns with R2), hence the looser bearing bound.
  EXPECT_LT(Mean(sweep.Values("R3_separation_tracking_error_mean_pct")), 8.0);
  EXPECT_LT(Worst(sweep.Values("R3_separation_tracking_error_mean_pct")), 20.0);
  EXPECT_LT(Mean(sweep.Values("R3_bearing_tracking_error_mean_deg")), 14.0);
  EXPECT_LT(Worst(sweep.Values("R3_final_separation_error_pct")), 5.0);
  EXPECT_GE(Least(sweep.Values("R3_formation_held_fraction")), 0.85);
  EXPECT_GT(Least(sweep.Values("R3_planned_excursion_s")), 1.0) << "R3 never avoided the box";
  // R3's detour without a recovery episode and without reversing: the
  // obstacle memory keeps the box passed in the detector's blind band from
  // reading as a collision (obstacle_memory.h); R2 has none either.
  EXPECT_EQ(Worst(sweep.Values("R3_longest_recovery_s")), 0.0);
  EXPECT_EQ(Worst(sweep.Values("R2_longest_recovery_s")), 0.0);
  EXPECT_LE(Worst(sweep.Values("R3_reversing_s")), 0.1);
}

TEST(ClosedLoopSweep, PaperLeaderFollowingTracksAndRecoversFromTheRestraintOnTenSeeds) {
  if (kThreadSanitizer) GTEST_SKIP() << kNotUnderTsan;
  Sweep sweep;
  RunSweep("paper_leader_following.yaml", {"--duration", "80"}, &sweep);
  EXPECT_GE(sweep.success_fraction, 0.9);
  // Outside the restraint and 3 s after it: separation within 5 % on
  // average, bearing within 5° (Fig. 17); the leader's v and ω from the EKF
  // within 10 % (Fig. 16).
  EXPECT_LT(Mean(sweep.Values("R2_separation_tracking_error_nominal_mean_pct")), 5.0);
  EXPECT_LT(Worst(sweep.Values("R2_separation_tracking_error_nominal_mean_pct")), 5.0);
  EXPECT_LT(Mean(sweep.Values("R2_bearing_tracking_error_nominal_mean_deg")), 5.0);
  EXPECT_LT(Mean(sweep.Values("leader_velocity_R2_v_error_nominal_mean_pct")), 10.0);
  EXPECT_LT(Mean(sweep.Values("leader_velocity_R2_omega_error_nominal_mean_pct")), 10.0);
  // Back in formation after the release, every seed, and within "a few
  // seconds" (Fig. 17): 3.4 s is the exact truck model's figure at k1 = 2
  // (configs/paper_leader_following.yaml), the loop's median 3.55 s.
  EXPECT_EQ(Least(sweep.Values("R2_fault_recovered")), 1.0);
  EXPECT_LE(Worst(sweep.Values("R2_fault_recovery_s")), 4.0);
  EXPECT_EQ(sweep.Values("R2_fault_recovered").size(), 10u);
}

}  // namespace
}  // namespace omniform::testing
