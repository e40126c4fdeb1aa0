// VideoCanvas (video_canvas.h): the top view and the camera insets of one video frame.
#include "omniform/report/video_canvas.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "omniform/report/collision_counter.h"
#include "omniform/report/plot_canvas.h"

namespace omniform::report {

namespace {

constexpr int kTopViewPixels = 720, kInsetWidthPixels = 320, kMinCells = 3;
constexpr double kMinWorldSide = 2.0;  // [m]
const cv::Scalar kBackground(255, 255, 255), kGrid(225, 225, 225), kObstacle(150, 150, 150);
const cv::Scalar kLeaderPath(200, 150, 60), kObjectPath(120, 160, 200), kObject(60, 110, 170);
const cv::Scalar kContact(0, 0, 220), kText(20, 20, 20), kInsetBackground(0, 0, 0), kNoFrame(70, 70, 70);

int Even(double pixels) { return std::max(2, 2 * static_cast<int>(std::lround(pixels / 2.0))); }

std::vector<cv::Point> Polygon(const VideoCanvas& canvas, const std::vector<controllers::BodyPoint>& points) {
  std::vector<cv::Point> pixels;
  pixels.reserve(points.size());
  for (const auto& p : points) pixels.push_back(canvas.ToPixel(p.x, p.y));
  return pixels;
}

/// Corners of a rectangle length × width centred on `pose`, counter-clockwise.
std::vector<controllers::BodyPoint> Rectangle(const controllers::Pose& pose, double length, double width) {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  constexpr double kCorners[4][2] = {{0.5, 0.5}, {-0.5, 0.5}, {-0.5, -0.5}, {0.5, -0.5}};
  std::vector<controllers::BodyPoint> corners;
  for (const auto& corner : kCorners) {
    const double u = corner[0] * length, v = corner[1] * width;
    corners.push_back({pose.x + c * u - s * v, pose.y + s * u + c * v});
  }
  return corners;
}

void PutText(cv::Mat& image, const std::string& text, cv::Point at, double font_scale, const cv::Scalar& color,
             int thickness = 1) {
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, font_scale, color, thickness, cv::LINE_AA);
}

}  // namespace

VideoCanvas::VideoCanvas(const ReportOptions& options, std::vector<int> robots, const cv::Rect2d& world, double scale)
    : options_(options), robots_(std::move(robots)), world_(world), scale_(scale) {
  if (robots_.empty()) throw std::invalid_argument("video: no robot to show");
  if (!(world.width > 0) || !(world.height > 0)) throw std::invalid_argument("video: empty world region");
  if (!(scale > 0.0 && scale <= 4.0)) throw std::invalid_argument("video: scale must be in (0, 4], got " + std::to_string(scale));
  top_ = Even(kTopViewPixels * scale);
  inset_width_ = Even(kInsetWidthPixels * scale);
  cell_height_ = top_ / std::max<int>(kMinCells, static_cast<int>(robots_.size()));
  size_ = cv::Size(top_ + inset_width_, top_);
  pixels_per_metre_ = top_ / std::max(world.width, world.height);
  origin_ = {world.x + world.width / 2, world.y + world.height / 2};
  DrawBackground();
}

cv::Rect VideoCanvas::InsetRect(size_t index) const {
  return cv::Rect(top_, static_cast<int>(index) * cell_height_, inset_width_, cell_height_);
}

cv::Point VideoCanvas::ToPixel(double x, double y) const {
  const double u = top_ / 2.0 + (x - origin_.x) * pixels_per_metre_;
  const double v = top_ / 2.0 - (y - origin_.y) * pixels_per_metre_;
  return {static_cast<int>(std::lround(std::clamp(u, -1e6, 1e6))), static_cast<int>(std::lround(std::clamp(v, -1e6, 1e6)))};
}

void VideoCanvas::DrawBackground() {
  layer_ = cv::Mat(top_, top_, CV_8UC3, kBackground);
  const double step = pixels_per_metre_ >= 20 ? 1.0 : 5.0;
  const double half = top_ / (2 * pixels_per_metre_);
  for (double x = std::ceil((origin_.x - half) / step) * step; x <= origin_.x + half; x += step) {
    cv::line(layer_, ToPixel(x, origin_.y - half), ToPixel(x, origin_.y + half), kGrid, 1);
  }
  for (double y = std::ceil((origin_.y - half) / step) * step; y <= origin_.y + half; y += step) {
    cv::line(layer_, ToPixel(origin_.x - half, y), ToPixel(origin_.x + half, y), kGrid, 1);
  }
  for (const auto& obstacle : options_.obstacles) {
    const auto polygon = Polygon(*this, CollisionCounter::ObstaclePolygon(obstacle));
    cv::fillPoly(layer_, std::vector<std::vector<cv::Point>>{polygon}, kObstacle, cv::LINE_AA);
  }
  std::vector<controllers::BodyPoint> leader;
  for (const auto& pose : options_.leader_path) leader.push_back({pose.x, pose.y});
  cv::polylines(layer_, Polygon(*this, leader), false, kLeaderPath, 1, cv::LINE_AA);
  for (const auto& path : options_.object_paths) cv::polylines(layer_, Polygon(*this, path), false, kObjectPath, 1, cv::LINE_AA);
  PutText(layer_, step == 1.0 ? "grid 1 m" : "grid 5 m", {6, top_ - 8}, std::max(0.3, 0.45 * scale_), kText);
}

void VideoCanvas::ExtendTrail(int robot, const controllers::Pose& pose) {
  const cv::Point pixel = ToPixel(pose.x, pose.y);
  const auto it = trail_end_.find(robot);
  if (it != trail_end_.end()) {
    cv::line(layer_, it->second, pixel, PaletteColor(robot - 1), std::max(1, static_cast<int>(std::lround(2 * scale_))),
             cv::LINE_AA);
  }
  trail_end_[robot] = pixel;
}

cv::Mat VideoCanvas::FitInset(const cv::Mat& bgr) const {
  if (bgr.empty() || bgr.type() != CV_8UC3) return {};
  cv::Mat cell(cell_height_, inset_width_, CV_8UC3, kInsetBackground);
  const double fit = std::min(static_cast<double>(inset_width_) / bgr.cols, static_cast<double>(cell_height_) / bgr.rows);
  const cv::Size fitted(std::clamp(static_cast<int>(std::lround(bgr.cols * fit)), 1, inset_width_),
                        std::clamp(static_cast<int>(std::lround(bgr.rows * fit)), 1, cell_height_));
  cv::Mat resized;
  cv::resize(bgr, resized, fitted, 0, 0, fit < 1.0 ? cv::INTER_AREA : cv::INTER_LINEAR);
  resized.copyTo(cell(cv::Rect((inset_width_ - fitted.width) / 2, (cell_height_ - fitted.height) / 2, fitted.width,
                               fitted.height)));
  return cell;
}

void VideoCanvas::DrawTruck(cv::Mat& image, const VideoRobotState& robot, double line_scale) const {
  const cv::Scalar color = PaletteColor(robot.id - 1);
  if (robot.desired) {
    const cv::Point p = ToPixel(robot.desired->x, robot.desired->y);
    const int arm = std::max(3, static_cast<int>(std::lround(7 * scale_)));
    cv::line(image, p - cv::Point(arm, arm), p + cv::Point(arm, arm), color, 1, cv::LINE_AA);
    cv::line(image, p - cv::Point(arm, -arm), p + cv::Point(arm, -arm), color, 1, cv::LINE_AA);
  }
  if (!robot.pose) return;
  const auto it = options_.footprints.find(robot.id);
  const Footprint footprint = it == options_.footprints.end() ? Footprint{} : it->second;
  const auto corners = Polygon(*this, Rectangle(*robot.pose, footprint.length, footprint.width));
  cv::fillPoly(image, std::vector<std::vector<cv::Point>>{corners}, color, cv::LINE_AA);
  cv::polylines(image, corners, true, kText, 1, cv::LINE_AA);
  const double c = std::cos(robot.pose->theta), s = std::sin(robot.pose->theta);
  const double reach = 0.5 * footprint.length;
  cv::line(image, ToPixel(robot.pose->x, robot.pose->y), ToPixel(robot.pose->x + c * reach, robot.pose->y + s * reach),
           kText, std::max(1, static_cast<int>(std::lround(line_scale))), cv::LINE_AA);
  PutText(image, "R" + std::to_string(robot.id), ToPixel(robot.pose->x, robot.pose->y) + cv::Point(8, -8),
          std::max(0.3, 0.45 * scale_), kText);
}

cv::Mat VideoCanvas::Draw(const VideoState& state, const std::vector<cv::Mat>& insets) const {
  cv::Mat image(size_, CV_8UC3, kInsetBackground);
  layer_.copyTo(image(TopViewRect()));
  cv::Mat top = image(TopViewRect());
  for (const VideoObjectState& object : state.objects) {
    config::ObjectConfig size;
    if (object.index >= 0 && static_cast<size_t>(object.index) < options_.objects.size()) {
      size = options_.objects[static_cast<size_t>(object.index)];
    }
    const auto corners = Polygon(*this, Rectangle(object.pose, size.length, size.width));
    cv::fillPoly(top, std::vector<std::vector<cv::Point>>{corners}, kObject, cv::LINE_AA);
    cv::polylines(top, corners, true, object.in_contact ? kContact : kText,
                  object.in_contact ? std::max(2, static_cast<int>(std::lround(3 * scale_))) : 1, cv::LINE_AA);
  }
  for (const VideoRobotState& robot : state.robots) DrawTruck(top, robot, 2 * scale_);
  const double font = std::max(0.35, 0.6 * scale_);
  const int line = std::max(10, static_cast<int>(std::lround(22 * scale_)));
  char time_text[32];
  std::snprintf(time_text, sizeof(time_text), "t = %.2f s", state.t);
  PutText(top, time_text, {8, line}, font, kText, std::max(1, static_cast<int>(std::lround(1.5 * scale_))));
  int row = 2;
  for (const VideoRobotState& robot : state.robots) {
    const std::string text = "R" + std::to_string(robot.id) + "  " + (robot.mode.empty() ? "-" : robot.mode);
    PutText(top, text, {8, row++ * line}, font, PaletteColor(robot.id - 1), std::max(1, static_cast<int>(std::lround(1.5 * scale_))));
  }
  for (size_t i = 0; i < robots_.size(); ++i) {
    const cv::Rect cell = InsetRect(i);
    cv::Mat target = image(cell);
    if (i < insets.size() && !insets[i].empty() && insets[i].size() == cell.size()) {
      insets[i].copyTo(target);
    } else {
      target.setTo(kNoFrame);
      PutText(target, "no frame", {cell.width / 2 - static_cast<int>(40 * scale_), cell.height / 2},
              std::max(0.35, 0.6 * scale_), cv::Scalar(220, 220, 220));
    }
    cv::rectangle(image, cell, cv::Scalar(255, 255, 255), 1);
    PutText(target, "R" + std::to_string(robots_[i]) + " camera", {6, line}, font, PaletteColor(robots_[i] - 1),
            std::max(1, static_cast<int>(std::lround(1.5 * scale_))));
  }
  return image;
}

cv::Rect2d VideoWorldBounds(const RunLog& log, const ReportOptions& options) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  const auto add = [&](double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x0 = std::min(x0, x);
    y0 = std::min(y0, y);
    x1 = std::max(x1, x);
    y1 = std::max(y1, y);
  };
  for (const auto& truth : log.truths) add(truth.x, truth.y);
  for (const auto& object : log.object_truths) add(object.x, object.y);
  for (const auto& object : options.objects) add(object.x, object.y);
  for (const auto& pose : options.leader_path) add(pose.x, pose.y);
  for (const auto& obstacle : options.obstacles) {
    for (const auto& p : CollisionCounter::ObstaclePolygon(obstacle)) add(p.x, p.y);
  }
  if (x0 > x1) x0 = y0 = -1.0, x1 = y1 = 1.0;
  double margin = Footprint{}.length;
  for (const auto& [id, footprint] : options.footprints) margin = std::max(margin, footprint.length);
  for (const auto& object : options.objects) margin = std::max(margin, std::hypot(object.length, object.width));
  x0 -= margin, y0 -= margin, x1 += margin, y1 += margin;
  const double side = std::max({x1 - x0, y1 - y0, kMinWorldSide});
  const double cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
  return {cx - side / 2, cy - side / 2, side, side};
}

void SetDesiredPositions(const omniform_msgs::formation_t& formation, const controllers::Pose& leader,
                         VideoState* state) {
  const size_t count = std::min({static_cast<size_t>(std::max<int16_t>(formation.num_robots, 0)),
                                 formation.shape_x.size(), formation.shape_y.size()});
  if (count == 0) return;
  const double c = std::cos(leader.theta), s = std::sin(leader.theta);
  for (VideoRobotState& robot : state->robots) {
    const auto k = static_cast<size_t>(robot.id - 1);
    if (robot.id <= 1 || k >= count) continue;
    const double dx = formation.scale * (formation.shape_x[k] - formation.shape_x[0]);
    const double dy = formation.scale * (formation.shape_y[k] - formation.shape_y[0]);
    robot.desired = controllers::BodyPoint{leader.x + c * dx - s * dy, leader.y + s * dx + c * dy};
  }
}

}  // namespace omniform::report
