// The verdict of a follower that carries an object (run_metrics.h): its
// desired place is inside the object, so it meets the final criterion with
// its grasp (it and its leader touch the carried object on at least
// kSuccessMinFinalGraspFraction of the last kFinalWindow) where its
// final_separation_error_pct is above kSuccessMaxFinalSeparationErrorPct.
// A hand-made circle run (report_test_util.h) with R2 held 6 % behind its
// desired place, and a box whose SIM.OBJECT_TRUTH is added by hand.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "omniform/report/run_metrics.h"
#include "report_test_util.h"

namespace omniform::report {
namespace {

using ::testing::HasSubstr;

struct GraspRun {
  RunLog log;
  ReportOptions options;
};

// R2 at 6 % beyond l_des for the whole run; the box (declared carried or not)
// touched by whoever `touching(t)` names, one sample a tick.
GraspRun MakeGraspRun(const std::string& name, bool carried, const std::function<std::vector<int>(double)>& touching,
                      double follower_l = 0.636) {
  testing::CircleRunSpec spec;
  spec.follower_l = follower_l;
  spec.early_follower_l = follower_l;
  const std::string path = testing::TempPath(name);
  testing::WriteCircleRun(path, spec);
  GraspRun run;
  run.log = ReadRunLog(path);
  std::filesystem::remove(path);
  config::ObjectConfig box;
  box.carried = carried;
  run.options.objects = {box};
  const int ticks = static_cast<int>(std::lround(spec.duration / testing::kTick));
  for (int k = 0; k < ticks; ++k) {
    const double t = k * testing::kTick;
    run.log.object_truths.push_back(
        testing::ObjectTouchedBy(k, static_cast<int64_t>(std::llround(t * 1e6)), touching(t)));
  }
  return run;
}

RunMetrics Metrics(const GraspRun& run) {
  return ComputeRunMetrics(run.log, BuildRunSeries(run.log, run.options.d), run.options);
}

std::vector<int> Both(double) { return {1, 2}; }

TEST(CarriedGraspVerdict, FollowerHoldingTheCarriedObjectAgainstItsLeaderSucceedsPastTheSeparationLimit) {
  const RunMetrics m = Metrics(MakeGraspRun("grasp_held.lcm", true, Both));
  const RobotMetrics& r2 = m.robots.at(1);
  ASSERT_TRUE(r2.final_separation_error_pct);
  // The metric itself is unchanged: |l − l_des| / l_des.
  EXPECT_NEAR(*r2.final_separation_error_pct, 6.0, 1e-6);
  ASSERT_TRUE(m.success);
  EXPECT_TRUE(*m.success) << m.verdict;
}

TEST(CarriedGraspVerdict, WithoutAnObjectTheSameFollowerFails) {
  GraspRun run = MakeGraspRun("grasp_none.lcm", true, Both);
  run.log.object_truths.clear();
  const RunMetrics m = Metrics(run);
  ASSERT_TRUE(m.success);
  EXPECT_FALSE(*m.success);
  EXPECT_THAT(m.verdict, HasSubstr("R2 final_separation_error_pct 6.00 > 5.00"));
}

TEST(CarriedGraspVerdict, TheLeaderLettingGoInTheFinalWindowFailsTheFollower) {
  // R1 off the box from 16 s: the last 5 s are t >= 14.95 s, 101 samples of
  // which R1 and R2 both touch the box in 21 (t = 14.95 … 15.95).
  const RunMetrics m = Metrics(MakeGraspRun("grasp_leader_off.lcm", true, [](double t) -> std::vector<int> {
    if (t >= 16.0 - 1e-9) return {2};
    return {1, 2};
  }));
  ASSERT_TRUE(m.success);
  EXPECT_FALSE(*m.success);
  EXPECT_THAT(m.verdict, HasSubstr("R2 final_separation_error_pct 6.00 > 5.00 and the carried object held 0.21 of "
                                   "the last 5.00 s < 0.95"));
}

TEST(CarriedGraspVerdict, TheGraspMustHoldOnNinetyFivePerCentOfTheFinalWindow) {
  // Both touch but for the last `off` seconds of the 20 s run: held on
  // (101 − off / 50 ms) of the final window's 101 samples.
  const auto run_off_for = [](double off, const std::string& name) {
    return Metrics(MakeGraspRun(name, true, [off](double t) -> std::vector<int> {
      if (t >= 20.0 - off - 1e-9) return {2};
      return {1, 2};
    }));
  };
  const RunMetrics held = run_off_for(0.25, "grasp_96.lcm");  // 96 of 101: 0.950
  ASSERT_TRUE(held.success);
  EXPECT_TRUE(*held.success) << held.verdict;
  const RunMetrics lost = run_off_for(0.30, "grasp_95.lcm");  // 95 of 101: 0.941
  ASSERT_TRUE(lost.success);
  EXPECT_FALSE(*lost.success);
  EXPECT_THAT(lost.verdict, HasSubstr("the carried object held 0.94 of the last 5.00 s < 0.95"));
}

TEST(CarriedGraspVerdict, AnObjectNotCarriedIsNoGraspButACollision) {
  const RunMetrics m = Metrics(MakeGraspRun("grasp_not_carried.lcm", false, Both));
  ASSERT_TRUE(m.success);
  EXPECT_FALSE(*m.success);
  EXPECT_THAT(m.verdict, HasSubstr("collisions robot_object"));
  EXPECT_THAT(m.verdict, HasSubstr("R2 final_separation_error_pct 6.00 > 5.00"));
}

TEST(CarriedGraspVerdict, AFollowerWithinTheSeparationLimitNeedsNoGrasp) {
  // 4 % off and the box never touched: the ordinary criterion is met.
  const RunMetrics m = Metrics(MakeGraspRun("grasp_close.lcm", true, [](double) { return std::vector<int>{}; }, 0.624));
  ASSERT_TRUE(m.success);
  EXPECT_TRUE(*m.success) << m.verdict;
}

}  // namespace
}  // namespace omniform::report
