// The metrics the new simulator messages make possible (run_metrics.h):
// frames rendered / corrupted from POSE_TRUTH's frame_corruption, the rejected
// shares of corrupted and clean frames, and the pushed object's contact
// fraction and path error (object_path.h), on hand-made logs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/core/persistence.hpp>

#include <cmath>
#include <filesystem>

#include "omniform/config/scenario_config.h"
#include "omniform/controllers/leader_reference.h"
#include "omniform/report/object_path.h"
#include "omniform/report/run_metrics.h"
#include "report_test_util.h"

namespace omniform::report {
namespace {

using Truth = omniform_msgs::pose_truth_t;
using testing::TempPath;

RunMetrics MetricsOfLog(const std::string& path, const ReportOptions& options) {
  const RunLog log = ReadRunLog(path);
  std::filesystem::remove(path);
  return ComputeRunMetrics(log, BuildRunSeries(log, options.d), options);
}

// R1: clean, tearing, snow, none, clean, colour bleeding, lost sync, dropped,
// clean, clean; the vision rejects ticks 1, 2, 5 (caught) and 8 (a clean frame
// thrown away); it misses 6 and 7. R2: clean but for no frame at tick 3;
// tick 0 rejected.
std::vector<testing::FrameTick> FrameTable() {
  const int8_t codes[10] = {Truth::FRAME_CLEAN, Truth::FRAME_TEARING,   Truth::FRAME_SNOW,    Truth::FRAME_NONE,
                            Truth::FRAME_CLEAN, Truth::FRAME_COLOR_BLEEDING, Truth::FRAME_LOST_SYNC,
                            Truth::FRAME_DROPPED, Truth::FRAME_CLEAN, Truth::FRAME_CLEAN};
  std::vector<testing::FrameTick> ticks;
  for (int k = 0; k < 10; ++k) {
    ticks.push_back({1, k, codes[k], k == 1 || k == 2 || k == 5 || k == 8});
    ticks.push_back({2, k, static_cast<int8_t>(k == 3 ? Truth::FRAME_NONE : Truth::FRAME_CLEAN), k == 0});
  }
  return ticks;
}

TEST(FrameMetrics, RenderedAndCorruptedComeFromTheTruthNotTheImages) {
  const std::string path = TempPath("frames.lcm");
  testing::WriteFramesRun(path, FrameTable());
  const RunMetrics m = MetricsOfLog(path, {});
  // 20 ticks, 2 without a frame; 5 of R1's corrupted (tearing .. dropped).
  EXPECT_EQ(m.frames_rendered, 18);
  EXPECT_EQ(m.frames_corrupted, 5);
  EXPECT_EQ(m.frames_rejected, 5);
  // Counts of a handful of ticks: exact but for the division's round-off.
  ASSERT_TRUE(m.frames_rejected_of_corrupted_pct && m.frames_clean_rejected_pct);
  EXPECT_NEAR(*m.frames_rejected_of_corrupted_pct, 100.0 * 3 / 5, 1e-12);  // ticks 1, 2, 5 of 1, 2, 5, 6, 7
  EXPECT_NEAR(*m.frames_clean_rejected_pct, 100.0 * 2 / 13, 1e-12);         // R1 tick 8, R2 tick 0 of 4 + 9
}

TEST(FrameMetrics, WithoutTruthRenderedIsTheImagesAndCorruptedDoesNotApply) {
  const std::string path = TempPath("no_truth.lcm");
  testing::WriteCircleRun(path);
  RunLog log = ReadRunLog(path);
  std::filesystem::remove(path);
  log.truths.clear();
  const RunMetrics m = ComputeRunMetrics(log, BuildRunSeries(log, 0.1), {});
  EXPECT_EQ(m.frames_rendered, 800);  // the R<i>.IMAGE messages
  EXPECT_FALSE(m.frames_corrupted);
  EXPECT_FALSE(m.frames_rejected_of_corrupted_pct);
  EXPECT_EQ(m.frames_rejected, 80);
}

TEST(FrameMetrics, JsonCarriesTheCountsAndTheShares) {
  const std::string path = TempPath("frames_json.lcm");
  testing::WriteFramesRun(path, FrameTable());
  const RunMetrics m = MetricsOfLog(path, {});
  const std::string json = TempPath("frames.json");
  ASSERT_TRUE(WriteMetricsJson(m, json));
  cv::FileStorage fs(json, cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
  EXPECT_EQ(static_cast<int>(fs["frames"]["rendered"]), 18);
  EXPECT_EQ(static_cast<int>(fs["frames"]["corrupted"]), 5);
  EXPECT_NEAR(static_cast<double>(fs["frames"]["rejected_of_corrupted_pct"]), 60.0, 1e-9);
  EXPECT_NEAR(static_cast<double>(fs["frames"]["clean_rejected_pct"]), 100.0 * 2 / 13, 1e-9);
  std::filesystem::remove(json);
}

TEST(ObjectPath, OnALineItIsTheReferenceTranslatedByTheInitialOffset) {
  controllers::SegmentSpec line;
  line.kind = controllers::SegmentKind::kLine;
  line.speed = 0.2;
  line.length = 4.0;
  const controllers::LeaderReference g({line}, {0, 0, 0});
  config::ObjectConfig box;
  box.x = 1.0;
  box.y = 0.25;
  const auto path = ObjectReferencePath(SampleLeaderReference(g), {0, 0, 0}, box);
  ASSERT_GE(path.size(), 2u);
  // The line y = 0.25 from x = 1 to 5: exact up to round-off.
  EXPECT_NEAR(path.front().x, 1.0, 1e-12);
  EXPECT_NEAR(path.back().x, 5.0, 1e-12);
  EXPECT_NEAR(DistanceToPolyline({3.0, 0.0}, path), 0.25, 1e-12);
  EXPECT_NEAR(DistanceToPolyline({3.0, 0.25}, path), 0.0, 1e-12);
  EXPECT_NEAR(DistanceToPolyline({6.0, 0.25}, path), 1.0, 1e-12);  // beyond the end: to the end point
}

TEST(ObjectPath, OnACircleTheOffsetTurnsWithTheReference) {
  // g on a circle of radius R about (0, R) from the origin heading +x; an
  // object 1 m ahead of R1 stays 1 m ahead along the heading, so its path is
  // the circle of radius sqrt(R² + 1) about the same centre.
  const double radius = 1.05;
  controllers::SegmentSpec circle;
  circle.kind = controllers::SegmentKind::kCircle;
  circle.speed = 0.4;
  circle.radius = radius;
  circle.duration = 2 * testing::kPi * radius / 0.4;  // once round
  const controllers::LeaderReference g({circle}, {0, 0, 0});
  config::ObjectConfig box;
  box.x = 1.0;
  const auto path = ObjectReferencePath(SampleLeaderReference(g), {0, 0, 0}, box);
  const double object_radius = std::hypot(radius, 1.0);
  // Samples 4 mm apart on g are 5.5 mm apart on the object's circle: chords
  // within (5.5 mm)² / (8 · 1.45 m) = 2.6 µm of it.
  for (const double angle : {0.3, 1.7, 3.0, 4.4, 5.9}) {
    const controllers::BodyPoint on{object_radius * std::cos(angle), radius + object_radius * std::sin(angle)};
    EXPECT_NEAR(DistanceToPolyline(on, path), 0.0, 1e-5) << angle;
    const controllers::BodyPoint out{(radius + 1.0) * std::cos(angle), radius + (radius + 1.0) * std::sin(angle)};
    EXPECT_NEAR(DistanceToPolyline(out, path), radius + 1.0 - object_radius, 1e-5) << angle;
  }
}

ReportOptions LineRunOptions(const std::string& leader_mode = "path", double box_y = 0.0) {
  return ReportOptionsFromConfig(
      config::LoadScenarioConfigFromString(testing::LineRunConfigYaml("pushed_box", 1.0, box_y, leader_mode), "line.yaml"));
}

TEST(ObjectMetrics, ABoxPushedAlongALineHasTheHandComputedContactAndPathError) {
  const std::string path = TempPath("box.lcm");
  testing::WriteLineRun(path);
  const RunMetrics m = MetricsOfLog(path, LineRunOptions());
  // After settle = 5 s: ticks 100..399 (300), in contact at [5, 8) and
  // [9, 16) s: 60 + 140 ticks.
  ASSERT_TRUE(m.object_contact_fraction);
  EXPECT_NEAR(*m.object_contact_fraction, 200.0 / 300.0, 1e-12);
  // The path is y = 0 for x in [1, 5]; the box stays within that x range and
  // swerves by 0.1 sin(π t / 20): 0.1 m at t = 10 s exactly.
  ASSERT_TRUE(m.object_path_error_max_m);
  EXPECT_NEAR(*m.object_path_error_max_m, 0.1, 1e-12);
}

TEST(ObjectMetrics, PathErrorIsAgainstTheConfiguredStartAndOmittedWithoutAReference) {
  const std::string shifted = TempPath("box_shifted.lcm");
  testing::WriteLineRun(shifted);
  // The config puts the box 0.3 m to the left: the logged box (y in [0, 0.1])
  // is 0.3 m off its path at t = 0.
  EXPECT_NEAR(*MetricsOfLog(shifted, LineRunOptions("path", 0.3)).object_path_error_max_m, 0.3, 1e-12);
  const std::string explorer = TempPath("box_explorer.lcm");
  testing::WriteLineRun(explorer);
  const RunMetrics m = MetricsOfLog(explorer, LineRunOptions("explorer"));
  EXPECT_FALSE(m.object_path_error_max_m);  // no g(t) to follow
  EXPECT_TRUE(m.object_contact_fraction);   // contact needs no config
  const std::string no_box = TempPath("no_box.lcm");
  testing::LineRunSpec spec;
  spec.box = false;
  testing::WriteLineRun(no_box, spec);
  const RunMetrics none = MetricsOfLog(no_box, LineRunOptions());
  EXPECT_FALSE(none.object_contact_fraction);
  EXPECT_FALSE(none.object_path_error_max_m);
}

}  // namespace
}  // namespace omniform::report
