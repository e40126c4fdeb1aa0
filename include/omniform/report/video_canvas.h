#pragma once
// One frame of the run's video (formation_report --video, run_video.h): the
// run seen from above on the left, each robot's latest camera frame as an
// inset on the right.
//
// Layout, at scale s (every size rounded to an even number of pixels, as
// MJPG wants): a square top view of 720 s px; a column of insets 320 s px
// wide, one cell per robot, each max(3, n)-th of the height (320 × 240 s px
// for up to three robots, a 640 × 480 frame exactly). A frame is fitted into
// its cell keeping its aspect ratio, centred, the rest black; a robot without
// a usable frame shows a grey "no frame" cell.
//
// The top view draws, over a 1 m grid (5 m when 1 m is under 20 px): the
// obstacles (grey), the leader's reference g(t) (thin blue) and each
// object's path (thin brown), every robot's trail so far (its palette
// colour, as in the figures), the movable objects at their poses (brown,
// outlined red while a truck touches them), each truck's footprint at its pose
// with a heading line, the formation's desired positions (crosses), the
// run's time and each robot's mode. World frame: x right, y up, equal aspect.
#include <opencv2/core.hpp>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "omniform/controllers/controller_types.h"
#include "omniform/messages/messages.h"
#include "omniform/report/run_metrics.h"

namespace omniform::report {

struct VideoRobotState {
  int id = 0;
  std::optional<controllers::Pose> pose;          ///< truth; empty: not drawn
  std::string mode;                               ///< "" before the first R<i>.MODE
  std::optional<controllers::BodyPoint> desired;  ///< the formation's position for it [m]
};

struct VideoObjectState {
  int index = 0;  ///< into the config's objects (for its size)
  controllers::Pose pose;
  bool in_contact = false;
};

/// What one video frame shows.
struct VideoState {
  double t = 0.0;  ///< [s] since the run's start
  std::vector<VideoRobotState> robots;  ///< in the canvas's robot order
  std::vector<VideoObjectState> objects;
};

/// Sets each follower's `desired` in `state` from the formation in force:
/// robot k's place is p₁ + R(θ₁) · scale · (r_k − r_1), r in the formation's
/// frame, p₁, θ₁ the leader's pose. Robots the formation does not hold are
/// left as they are. Shared by formation_report's video and the live view.
void SetDesiredPositions(const omniform_msgs::formation_t& formation, const controllers::Pose& leader,
                         VideoState* state);

class VideoCanvas {
 public:
  /// `robots`: ids in inset order (ascending), at least one; `world`: the
  /// region of the floor to show [m]; `scale` in (0, 4]. The scene (trucks'
  /// footprints, obstacles, objects' sizes, g and the objects' paths) comes
  /// from `options`. Throws std::invalid_argument for an empty `robots`, an
  /// empty `world` or a bad scale.
  VideoCanvas(const ReportOptions& options, std::vector<int> robots, const cv::Rect2d& world, double scale);

  cv::Size size() const { return size_; }
  cv::Rect TopViewRect() const { return cv::Rect(0, 0, top_, top_); }
  /// The inset cell of the robot at `index` of the robot order.
  cv::Rect InsetRect(size_t index) const;
  /// Pixel of the world point (x, y) in the canvas.
  cv::Point ToPixel(double x, double y) const;

  /// `bgr` (any size, CV_8UC3) fitted into an inset cell; empty stays empty ("no frame").
  cv::Mat FitInset(const cv::Mat& bgr) const;
  /// Extends the robot's trail to `pose` on the persistent layer.
  void ExtendTrail(int robot, const controllers::Pose& pose);
  /// One frame: the trails so far, `state`, and `insets` (one per robot, in
  /// robot order, from FitInset; empty: "no frame").
  cv::Mat Draw(const VideoState& state, const std::vector<cv::Mat>& insets) const;

 private:
  void DrawBackground();
  void DrawTruck(cv::Mat& image, const VideoRobotState& robot, double line_scale) const;

  ReportOptions options_;
  std::vector<int> robots_;
  cv::Rect2d world_;
  double scale_;
  int top_ = 0, inset_width_ = 0, cell_height_ = 0;
  cv::Size size_;
  double pixels_per_metre_ = 1.0;
  cv::Point2d origin_;  ///< world point at the top view's centre
  cv::Mat layer_;       ///< background and trails, top_ × top_
  std::map<int, cv::Point> trail_end_;
};

/// The floor region a video shows: every truth pose, object sample, obstacle
/// and path point of the run, with a margin of a truck length, at least 2 m square.
cv::Rect2d VideoWorldBounds(const RunLog& log, const ReportOptions& options);

}  // namespace omniform::report
