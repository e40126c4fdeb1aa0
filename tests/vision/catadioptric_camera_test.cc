#include "omniform/vision/catadioptric_camera.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/ccalib/omnidir.hpp>

#include <random>

#include "vision_test_util.h"

namespace omniform::vision {
namespace {

using ::testing::HasSubstr;

// A calibration with every term of the model in play.
config::CameraParams DistortedCamera() {
  config::CameraParams p;
  p.xi = 0.9;
  p.fx = 190.0;
  p.fy = 185.0;
  p.cx = 322.5;
  p.cy = 237.25;
  p.skew = 0.8;
  p.distortion = {-0.12, 0.03, 0.002, -0.0015};
  return p;
}

cv::Point2d OpenCvProject(const config::CameraParams& p, const Eigen::Vector3d& body) {
  const Eigen::Vector3d cam = CatadioptricCamera::BodyToCamera(body);
  std::vector<cv::Point3d> points{{cam.x(), cam.y(), cam.z()}};
  std::vector<cv::Point2d> pixels;
  const cv::Matx33d k(p.fx, p.skew, p.cx, 0, p.fy, p.cy, 0, 0, 1);
  const cv::Vec4d d(p.distortion[0], p.distortion[1], p.distortion[2], p.distortion[3]);
  cv::omnidir::projectPoints(points, pixels, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), k, p.xi, d);
  return pixels[0];
}

// Points all around: below and a little above the viewpoint, 0.2–5 m out.
std::vector<Eigen::Vector3d> PointsAround(std::mt19937& rng, int count) {
  std::uniform_real_distribution<double> bearing(-testing::kPi, testing::kPi), range(0.2, 5.0), height(-0.4, 0.05);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < count; ++i) {
    const double b = bearing(rng), r = range(rng);
    points.emplace_back(r * std::cos(b), r * std::sin(b), height(rng));
  }
  return points;
}

TEST(CatadioptricCamera, ProjectsExactlyAsOpenCvOmnidir) {
  std::mt19937 rng(1);
  for (const config::CameraParams& params : {config::CameraParams{}, DistortedCamera()}) {
    const CatadioptricCamera camera(params);
    for (const Eigen::Vector3d& point : PointsAround(rng, 2000)) {
      const auto ours = camera.Project(point);
      ASSERT_TRUE(ours.has_value());
      const cv::Point2d theirs = OpenCvProject(params, point);
      // Same formula, same order of operations up to rounding: 1e-9 px.
      EXPECT_NEAR(ours->x(), theirs.x, 1e-9);
      EXPECT_NEAR(ours->y(), theirs.y, 1e-9);
    }
  }
}

TEST(CatadioptricCamera, LiftInvertsOpenCvsProjectionToTheRay) {
  std::mt19937 rng(2);
  for (const config::CameraParams& params : {config::CameraParams{}, DistortedCamera()}) {
    const CatadioptricCamera camera(params);
    double worst = 0;
    for (const Eigen::Vector3d& point : PointsAround(rng, 2000)) {
      const cv::Point2d pixel = OpenCvProject(params, point);
      const auto ray = camera.Lift({pixel.x, pixel.y});
      ASSERT_TRUE(ray.has_value());
      EXPECT_NEAR(ray->norm(), 1.0, 1e-12);
      worst = std::max(worst, std::acos(std::min(1.0, ray->dot(point.normalized()))));
    }
    // Newton's method converges to round-off: the angle error is ~1e-8 rad
    // only because acos near 1 loses half the digits; 1e-7 rad = 2e-5 px.
    EXPECT_LT(worst, 1e-7);
  }
}

TEST(CatadioptricCamera, ProjectOfLiftReturnsThePixel) {
  std::mt19937 rng(3);
  const CatadioptricCamera camera(DistortedCamera());
  std::uniform_real_distribution<double> u(140, 500), v(60, 420);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d pixel(u(rng), v(rng));
    const auto ray = camera.Lift(pixel);
    ASSERT_TRUE(ray.has_value());
    const auto back = camera.Project(*ray);
    ASSERT_TRUE(back.has_value());
    EXPECT_NEAR((*back - pixel).norm(), 0.0, 1e-9);
  }
}

TEST(CatadioptricCamera, ImageIsATopDownMapWithForwardToTheRight) {
  const CatadioptricCamera camera(config::CameraParams{});
  const auto ahead = camera.Project({1.0, 0.0, -0.2});
  const auto left = camera.Project({0.0, 1.0, -0.2});
  const auto near = camera.Project({0.3, 0.0, -0.2});
  const auto horizon = camera.Project({1.0, 0.0, 0.0});
  ASSERT_TRUE(ahead && left && near && horizon);
  EXPECT_GT(ahead->x(), 320.0);
  EXPECT_NEAR(ahead->y(), 240.0, 1e-12);
  EXPECT_LT(left->y(), 240.0);
  EXPECT_NEAR(left->x(), 320.0, 1e-12);
  EXPECT_LT(near->x(), ahead->x()) << "nearer floor points lie nearer the centre";
  EXPECT_NEAR(horizon->x(), 320.0 + 180.0, 1e-9) << "horizon at radius fx / xi";
  EXPECT_FALSE(camera.Project({0.0, 0.0, 1.0}).has_value()) << "straight up is not imaged with xi = 1";
  EXPECT_FALSE(camera.Project({0.0, 0.0, 0.0}).has_value());
}

TEST(CatadioptricCamera, PixelsOutsideTheModelsImageHaveNoRay) {
  config::CameraParams params;
  params.xi = 2.0;  // 1 + (1 - xi²) r² < 0 beyond r = 1/sqrt(3)
  const CatadioptricCamera camera(params);
  EXPECT_TRUE(camera.Lift({320.0 + 50.0, 240.0}).has_value());
  EXPECT_FALSE(camera.Lift({320.0 + 180.0, 240.0}).has_value());
  EXPECT_FALSE(camera.Lift({std::nan(""), 240.0}).has_value());
}

TEST(CatadioptricCamera, RejectsBadCalibrationByName) {
  config::CameraParams params;
  params.fx = 0.0;
  try {
    CatadioptricCamera camera(params);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), HasSubstr("fx must be > 0"));
  }
  params = {};
  params.xi = -0.1;
  EXPECT_THROW(CatadioptricCamera{params}, std::invalid_argument);
  params = {};
  params.distortion[1] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(CatadioptricCamera{params}, std::invalid_argument);
}

}  // namespace
}  // namespace omniform::vision
