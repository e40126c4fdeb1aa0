#pragma once
// Line plots drawn with OpenCV (cv::line, cv::putText), for the report's
// figures: panels stacked vertically, each with a title, axes with ticks at
// 1-2-5 steps and their labels, a grid, a legend, optional filled polygons
// (obstacles) and an optional equal aspect ratio (trajectories). A panel may
// label its y ticks with categories instead of numbers (mode timelines).
//
// Series are polylines in data units; a series may have gaps (separate
// segments), so that a missing estimate is not bridged by a straight line.
#include <opencv2/core.hpp>

#include <optional>
#include <string>
#include <vector>

namespace omniform::report {

struct PlotSeries {
  std::string label;  ///< in the legend; "" keeps it out
  cv::Scalar color{0, 0, 0};
  std::vector<std::vector<cv::Point2d>> segments;  ///< polylines, data units
  std::vector<cv::Point2d> marks;                  ///< drawn as circles (e.g. start poses)
  int thickness = 2;                               ///< px
  bool dashed = false;

  /// Appends (x, y) to the last segment, or ends the segment when y is empty.
  void Add(double x, std::optional<double> y);
};

struct PlotPolygon {
  std::vector<cv::Point2d> points;  ///< data units
  cv::Scalar color{160, 160, 160};
};

struct PlotPanel {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<PlotSeries> series;
  std::vector<PlotPolygon> polygons;
  std::vector<std::string> y_categories;  ///< non-empty: y ticks at 0..n-1 labelled with these
  bool equal_aspect = false;              ///< one metre is as long on both axes
};

/// Draws `panels` one above the other, each `panel_size` pixels; BGR, white background.
cv::Mat RenderPanels(const std::vector<PlotPanel>& panels, cv::Size panel_size = cv::Size(960, 400));

/// Colour `index` of a palette of eight distinguishable colours (BGR).
cv::Scalar PaletteColor(int index);

/// Tick positions at a 1-2-5 step covering [low, high], about `target` of them.
std::vector<double> NiceTicks(double low, double high, int target = 6);

}  // namespace omniform::report
