// The figures: which files, that they are real PNGs with the data drawn in,
// and the axes' tick arithmetic.
#include "omniform/report/report_figures.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <limits>

#include "omniform/report/plot_canvas.h"
#include "report_test_util.h"

namespace omniform::report {
namespace {

using ::testing::ElementsAre;

// Pixels exactly of `color` (anti-aliased lines keep their centre colour).
int CountColor(const cv::Mat& image, const cv::Scalar& color) {
  cv::Mat mask;
  cv::inRange(image, color, color, mask);
  return cv::countNonZero(mask);
}

TEST(ReportFigures, WritesEveryFigureOfThePaperAsANonEmptyPng) {
  const std::string log_path = testing::TempPath("figures.lcm");
  testing::WriteCircleRun(log_path);
  const RunSeries series = BuildRunSeries(ReadRunLog(log_path), 0.1);
  std::filesystem::remove(log_path);
  std::vector<config::ObstacleConfig> obstacles(1);
  obstacles[0].x = 0.0;
  obstacles[0].y = 3.0;
  obstacles[0].length = 0.5;
  obstacles[0].width = 0.5;
  const std::string dir = testing::TempPath("figures");
  std::filesystem::create_directories(dir);
  const std::vector<std::string> written = WriteReportFigures(series, obstacles, dir);
  EXPECT_THAT(written, ElementsAre(dir + "/trajectories.png", dir + "/mode_timeline.png", dir + "/lyapunov.png",
                                   dir + "/localizer.png", dir + "/separation_1_2.png",
                                   dir + "/separation_bearing_1_2.png", dir + "/leader_velocity_1_2.png"));
  const int panels[] = {1, 2, 1, 2, 1, 2, 2};
  for (size_t k = 0; k < written.size(); ++k) {
    EXPECT_GT(std::filesystem::file_size(written[k]), 5000u) << written[k];
    const cv::Mat image = cv::imread(written[k]);
    ASSERT_FALSE(image.empty()) << written[k];
    EXPECT_EQ(image.cols, 960);
    EXPECT_EQ(image.rows, 400 * panels[k]) << written[k];
  }
  // The robots' paths are drawn in their palette colours, the obstacle in grey.
  const cv::Mat trajectories = cv::imread(written[0]);
  EXPECT_GT(CountColor(trajectories, PaletteColor(0)), 200);
  EXPECT_GT(CountColor(trajectories, PaletteColor(1)), 200);
  EXPECT_GT(CountColor(trajectories, cv::Scalar(160, 160, 160)), 100);
  // The observer's mode and range error (Fig. 20), in the estimate's red.
  EXPECT_GT(CountColor(cv::imread(written[3]), cv::Scalar(40, 39, 214)), 200);
  // Truth, estimate (red) and desired are all on the separation figure.
  EXPECT_GT(CountColor(cv::imread(written[4]), cv::Scalar(40, 39, 214)), 200);
  // The follower's V (§IV-B) in its palette colour.
  EXPECT_GT(CountColor(cv::imread(written[2]), PaletteColor(1)), 200);
  std::filesystem::remove_all(dir);
}

TEST(ReportFigures, TheCarriedObjectsPathIsOnTheTrajectories) {
  const std::string log_path = testing::TempPath("object_figures.lcm");
  testing::WriteCircleRun(log_path);
  const RunSeries series = BuildRunSeries(ReadRunLog(log_path), 0.1);
  std::filesystem::remove(log_path);
  // A box pushed along a straight line through the middle of the plot (§VI-B.4).
  std::vector<omniform_msgs::object_truth_t> objects;
  for (int k = 0; k <= 100; ++k) {
    omniform_msgs::object_truth_t truth{};
    truth.object = 0;
    truth.tick = k;
    truth.x = -1.0 + 0.02 * k;
    truth.y = 0.0;
    objects.push_back(truth);
  }
  omniform_msgs::object_truth_t broken{};
  broken.x = std::numeric_limits<double>::quiet_NaN();  // skipped, never drawn
  objects.push_back(broken);
  const std::string dir = testing::TempPath("object_figures");
  std::filesystem::create_directories(dir);
  const cv::Scalar grey(90, 90, 90);
  const std::vector<std::string> without = WriteReportFigures(series, {}, dir);
  const int before = CountColor(cv::imread(without[0]), grey);
  const std::vector<std::string> with = WriteReportFigures(series, {}, dir, objects);
  ASSERT_EQ(without.size(), with.size());
  EXPECT_GT(CountColor(cv::imread(with[0]), grey), before + 200);
  std::filesystem::remove_all(dir);
}

TEST(ReportFigures, NothingToDrawWritesNothing) {
  const std::string dir = testing::TempPath("no_figures");
  std::filesystem::create_directories(dir);
  EXPECT_TRUE(WriteReportFigures(RunSeries{}, {}, dir).empty());
  EXPECT_THROW(WriteReportFigures(RunSeries{{}, 1.0, {RobotSeries{1, {}, {}, {}, 0, false}}, {}, {}, {}}, {},
                                  dir + "/missing"),
               std::runtime_error);
  std::filesystem::remove_all(dir);
}

TEST(PlotCanvas, NiceTicksAreOneTwoFiveSteps) {
  const auto ticks = NiceTicks(0.0, 1.0);
  ASSERT_EQ(ticks.size(), 6u);
  EXPECT_DOUBLE_EQ(ticks[1], 0.2);
  EXPECT_DOUBLE_EQ(ticks[5], 1.0);
  EXPECT_THAT(NiceTicks(-3.0, 47.0, 5), ElementsAre(0.0, 10.0, 20.0, 30.0, 40.0));
  using ::testing::DoubleEq;
  EXPECT_THAT(NiceTicks(0.13, 0.171, 4), ElementsAre(DoubleEq(0.14), DoubleEq(0.16)));  // step 0.01025 -> 0.02
  EXPECT_THAT(NiceTicks(0.131, 0.171, 5),
              ElementsAre(DoubleEq(0.14), DoubleEq(0.15), DoubleEq(0.16), DoubleEq(0.17)));
  EXPECT_TRUE(NiceTicks(1.0, 1.0).empty());
}

TEST(PlotCanvas, AGapInASeriesIsNotBridged) {
  PlotSeries series;
  series.color = cv::Scalar(255, 0, 0);
  series.Add(0, 0.0);
  series.Add(1, 1.0);
  series.Add(2, std::nullopt);
  series.Add(3, 1.0);
  series.Add(4, 0.0);
  ASSERT_EQ(series.segments.size(), 2u);
  EXPECT_EQ(series.segments[0].size(), 2u);
  EXPECT_EQ(series.segments[1].size(), 2u);
  PlotPanel panel;
  panel.series.push_back(series);
  const cv::Mat image = RenderPanels({panel}, cv::Size(500, 300));
  // Column of x = 2 (the gap) holds no line pixel; x = 1 and 3 do.
  const auto column_hits = [&](double x) {
    const int px = 90 + cvRound((x + 0.2) / 4.4 * (500 - 90 - 24));
    return CountColor(image.colRange(px - 1, px + 2), series.color);
  };
  EXPECT_GT(column_hits(0.5), 0);
  EXPECT_EQ(column_hits(2.0), 0);
  EXPECT_GT(column_hits(3.5), 0);
}

}  // namespace
}  // namespace omniform::report
