#pragma once
// Images the vision tests draw themselves (the renderer does not exist yet):
// a YUV 4:4:4 canvas (cv::Mat CV_8UC3 holding Y, U, V), packed to YUYV with
// the pair's chroma averaged, as a 4:2:2 encoder does; collars drawn by
// projecting their visible band with cv::omnidir::projectPoints.
#include <opencv2/ccalib/omnidir.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "omniform/config/robot_config.h"
#include "omniform/vision/image_view.h"

namespace omniform::vision::testing {

inline constexpr double kPi = 3.14159265358979323846;

/// Packs a Y,U,V canvas into YUYV: own Y per pixel, mean U and V per pair.
inline std::vector<std::uint8_t> PackYuyv(const cv::Mat& yuv) {
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(yuv.cols * yuv.rows * 2));
  for (int r = 0; r < yuv.rows; ++r) {
    for (int c = 0; c + 1 < yuv.cols; c += 2) {
      const cv::Vec3b a = yuv.at<cv::Vec3b>(r, c), b = yuv.at<cv::Vec3b>(r, c + 1);
      std::uint8_t* out = &bytes[static_cast<std::size_t>((r * yuv.cols + c) * 2)];
      out[0] = a[0];
      out[1] = static_cast<std::uint8_t>((a[1] + b[1] + 1) / 2);
      out[2] = b[0];
      out[3] = static_cast<std::uint8_t>((a[2] + b[2] + 1) / 2);
    }
  }
  return bytes;
}

inline ImageView View(const std::vector<std::uint8_t>& bytes, int width, int height) {
  return {bytes.data(), bytes.size(), width, height, PixelFormat::kYuyv};
}

/// A grey floor with a luminance texture and faint chroma that matches no colour.
inline cv::Mat TexturedFloor(int width, int height, std::uint32_t seed) {
  cv::Mat noise(height / 8 + 1, width / 8 + 1, CV_8UC3);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, cv::Scalar(60, 120, 120), cv::Scalar(200, 137, 137));
  cv::Mat floor;
  cv::resize(noise, floor, cv::Size(width, height), 0, 0, cv::INTER_LINEAR);
  return floor;
}

/// The config::ColorConfig's paint colour as a Scalar(Y, U, V).
inline cv::Scalar Paint(const config::ColorConfig& color) { return cv::Scalar(color.yuv[0], color.yuv[1], color.yuv[2]); }

/// Draws a collar (radius, centre height from `collar`, vertical band of
/// `band_height`) whose axis is at (x, y) in the observer's body frame [m],
/// filling the projected quads of its visible band.
inline void DrawCollar(cv::Mat& yuv, const config::CameraParams& camera, const config::CollarParams& collar,
                       double band_height, double x, double y, const cv::Scalar& paint) {
  const double range = std::hypot(x, y);
  const double toward = std::atan2(y, x) + kPi;  // from the axis back to the viewpoint
  const double half_arc = std::acos(collar.radius / range);
  constexpr int kArc = 96, kHeight = 12;
  std::vector<cv::Point3d> points;  // camera frame: x, −y, −z of the body frame
  for (int i = 0; i <= kArc; ++i) {
    const double angle = toward - half_arc + 2.0 * half_arc * i / kArc;
    for (int j = 0; j <= kHeight; ++j) {
      const double z = collar.height - 0.5 * band_height + band_height * j / kHeight - camera.mount_height;
      points.emplace_back(x + collar.radius * std::cos(angle), -(y + collar.radius * std::sin(angle)), -z);
    }
  }
  const cv::Matx33d k(camera.fx, camera.skew, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  const cv::Vec4d d(camera.distortion[0], camera.distortion[1], camera.distortion[2], camera.distortion[3]);
  std::vector<cv::Point2d> pixels;
  cv::omnidir::projectPoints(points, pixels, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, camera.xi, d);
  constexpr int kShift = 8;
  const auto at = [&](int i, int j) {
    const cv::Point2d& p = pixels[static_cast<std::size_t>(i * (kHeight + 1) + j)];
    return cv::Point(static_cast<int>(std::lround(p.x * (1 << kShift))), static_cast<int>(std::lround(p.y * (1 << kShift))));
  };
  for (int i = 0; i < kArc; ++i) {
    for (int j = 0; j < kHeight; ++j) {
      const cv::Point quad[4] = {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)};
      cv::fillConvexPoly(yuv, quad, 4, paint, cv::LINE_8, kShift);
    }
  }
}

/// The blobs of one colour as cv::connectedComponentsWithStats sees them:
/// rows of (area, left, top, width, height, centroid x, centroid y), sorted.
struct CvBlob {
  int area, left, top, width, height;
  double centroid_x, centroid_y;
  bool operator<(const CvBlob& o) const {
    if (top != o.top) return top < o.top;
    if (left != o.left) return left < o.left;
    if (area != o.area) return area < o.area;
    if (width != o.width) return width < o.width;
    if (height != o.height) return height < o.height;
    return centroid_x < o.centroid_x;
  }
};

inline std::vector<CvBlob> OpenCvBlobs(const cv::Mat& mask, int min_area) {
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<CvBlob> blobs;
  for (int label = 1; label < count; ++label) {
    const int area = stats.at<int>(label, cv::CC_STAT_AREA);
    if (area < min_area) continue;
    blobs.push_back({area, stats.at<int>(label, cv::CC_STAT_LEFT), stats.at<int>(label, cv::CC_STAT_TOP),
                     stats.at<int>(label, cv::CC_STAT_WIDTH), stats.at<int>(label, cv::CC_STAT_HEIGHT),
                     centroids.at<double>(label, 0), centroids.at<double>(label, 1)});
  }
  std::sort(blobs.begin(), blobs.end());
  return blobs;
}

}  // namespace omniform::vision::testing
