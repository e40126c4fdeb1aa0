// The stability monitor (lyapunov_monitor.h) on a real run: paper_switching
// (§IV, §VI-A, Figs. 11–12) simulated by formation_sim with its nodes in one
// process (memq://), the log read back as formation_report does.
#include <gtest/gtest.h>

#include <filesystem>

#include "omniform/report/lyapunov_monitor.h"
#include "omniform/report/run_log.h"
#include "omniform/report/run_series.h"
#include "report_test_util.h"
#include "tools/tool_runner.h"

namespace omniform::report {
namespace {

// §IV-B: V3 of eq. 23 is common to R3's modes and V12 is R2's, so V does not
// rise at a switch outside an obstacle encounter; R3 meets the box once and
// passes it with an entry and an exit (no chattering, Fig. 12).
TEST(LyapunovRun, PaperSwitchingKeepsVFromRisingOutsideTheObstacle) {
  const std::string log = testing::TempPath("lyapunov_run.lcm");
  const auto result = testing::RunTool({OMNIFORM_BINARY_DIR "/formation_sim", OMNIFORM_SOURCE_DIR "/configs/paper_switching.yaml",
                                        "--inproc", "--quiet", "--log", log, "--log-frames", "none"},
                                       -1, 0, 120);
  ASSERT_EQ(result.exit_code, 0) << result.stderr_text;
  const RunSeries series = BuildRunSeries(ReadRunLog(log), 0.1);
  std::filesystem::remove(log);
  const std::vector<FollowerLyapunov> monitors = MonitorLyapunov(series);
  ASSERT_EQ(monitors.size(), 2u);
  for (const FollowerLyapunov& m : monitors) {
    EXPECT_EQ(m.rises_outside_obstacles, 0) << "R" << m.id;
    int with_v = 0;
    for (const LyapunovSample& s : m.samples) with_v += s.v ? 1 : 0;
    EXPECT_GT(with_v, static_cast<int>(m.samples.size()) * 9 / 10) << "R" << m.id;
  }
  const FollowerLyapunov& r3 = monitors[1];
  ASSERT_EQ(r3.id, 3);
  ASSERT_GE(r3.encounters.size(), 1u);
  EXPECT_LE(*r3.encounter_switches_max, 2);
  EXPECT_GE(r3.judged, 1);
}

}  // namespace
}  // namespace omniform::report
