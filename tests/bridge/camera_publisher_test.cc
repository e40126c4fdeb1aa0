// CameraPublisher on video files the tests write with cv::VideoWriter, over memq://.
#include "omniform/bridge/camera_publisher.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "agents/test_util.h"
#include "omniform/config/scenario_config.h"
#include "omniform/vision/catadioptric_camera.h"
#include "omniform/vision/color_blob_extractor.h"

namespace omniform::bridge {
namespace {

using omniform::testing::WaitFor;

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("omniform_bridge_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

// A YUYV colour as the BGR that OpenCV's YUYV → BGR conversion gives.
cv::Vec3b BgrOf(int y, int u, int v) {
  cv::Mat yuyv(1, 2, CV_8UC2);
  yuyv.at<cv::Vec2b>(0, 0) = {static_cast<uint8_t>(y), static_cast<uint8_t>(u)};
  yuyv.at<cv::Vec2b>(0, 1) = {static_cast<uint8_t>(y), static_cast<uint8_t>(v)};
  cv::Mat bgr;
  cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
  return bgr.at<cv::Vec3b>(0, 0);
}

// An omni image of the default camera: black outside the mirror, a grey
// floor, and the collar of a teammate `range` m straight ahead, ray-cast
// through the camera model (collar radius 0.1 m, band 0.15..0.25 m above the
// floor, camera 0.40 m up: CollarParams / CameraParams defaults).
cv::Mat OmniScene(const config::CameraParams& camera, const config::CollarParams& collar, double range,
                  const cv::Vec3b& collar_bgr) {
  const vision::CatadioptricCamera model(camera);
  const cv::Vec3b floor = BgrOf(100, 128, 128);
  const double max_z = std::sin(camera.max_elevation);
  const double band_low = collar.height - collar.band_height / 2 - camera.mount_height;
  const double band_high = collar.height + collar.band_height / 2 - camera.mount_height;
  cv::Mat image(camera.height, camera.width, CV_8UC3, cv::Scalar(0, 0, 0));
  // Only the pixels near the collar are ray-cast (ASan makes 300 k lifts slow).
  const auto centre = model.Project({range, 0.0, collar.height - camera.mount_height});
  const int u0 = static_cast<int>(centre->x()), v0 = static_cast<int>(centre->y());
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const bool near = std::abs(u - u0) < 40 && std::abs(v - v0) < 40;
      const double r = std::hypot(u - camera.cx, v - camera.cy);
      const bool inside = r < camera.fx * 0.9;  // well within the mirror (its rim is beyond fx/ξ = 180 px)
      if (!near && !inside) continue;
      const auto ray = model.Lift({u, v});
      if (!ray || ray->z() > max_z) continue;  // outside the mirror: black
      cv::Vec3b colour = floor;
      if (!near) {
        image.at<cv::Vec3b>(v, u) = colour;
        continue;
      }
      // The near side of the collar's cylinder, centred (range, 0) in the body frame.
      const double a = ray->x() * ray->x() + ray->y() * ray->y();
      const double b = -2 * range * ray->x();
      const double c = range * range - collar.radius * collar.radius;
      const double disc = b * b - 4 * a * c;
      if (a > 0 && disc >= 0) {
        const double t = (-b - std::sqrt(disc)) / (2 * a);
        const double z = t * ray->z();
        if (t > 0 && z >= band_low && z <= band_high) colour = collar_bgr;
      }
      image.at<cv::Vec3b>(v, u) = colour;
    }
  }
  return image;
}

// Writes `count` copies of `image` as an MJPG AVI.
std::string WriteVideo(const std::string& name, const cv::Mat& image, int count, double fps = 20) {
  const std::string path = TempPath(name);
  cv::VideoWriter writer(path, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps, image.size());
  EXPECT_TRUE(writer.isOpened()) << path;
  for (int i = 0; i < count; ++i) {
    cv::Mat frame = image.clone();
    // A frame number on the floor (the black band outside the mirror must
    // stay black: the corrupt-frame check reads it).
    cv::putText(frame, std::to_string(i), {300, 330}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {200, 200, 200});
    writer.write(frame);
  }
  writer.release();
  return path;
}

// Collects R<robot>.IMAGE.
class FrameSink {
 public:
  FrameSink(agents::Bus& bus, int robot) : bus_(bus) {
    id_ = bus.Subscribe<omniform_msgs::frame_t>(messages::RobotChannel(robot, messages::kImage), mailbox_,
                                          [this](const omniform_msgs::frame_t& f) {
                                            std::lock_guard lock(mutex_);
                                            frames_.push_back(f);
                                          });
  }
  // Queued deliveries hold the subscriber, which holds the mailbox: break the cycle.
  ~FrameSink() {
    bus_.Unsubscribe(id_);
    mailbox_->Close();
  }
  size_t Pump() {
    agents::Mailbox::Item item;
    while (mailbox_->Wait(&item, std::chrono::steady_clock::now()) == agents::Mailbox::WaitResult::kItem) item.run();
    std::lock_guard lock(mutex_);
    return frames_.size();
  }
  std::vector<omniform_msgs::frame_t> frames() {
    std::lock_guard lock(mutex_);
    return frames_;
  }

 private:
  agents::Bus& bus_;
  agents::Bus::SubscriptionId id_ = 0;
  std::shared_ptr<agents::Mailbox> mailbox_ = std::make_shared<agents::Mailbox>();
  std::mutex mutex_;
  std::vector<omniform_msgs::frame_t> frames_;
};

struct Lines {
  Reporter sink() {
    return [this](const std::string& line) {
      std::lock_guard lock(mutex);
      lines.push_back(line);
    };
  }
  std::mutex mutex;
  std::vector<std::string> lines;
};

CameraPublisherParams Params(const std::string& source, double rate_hz = 200) {
  CameraPublisherParams p;
  p.robot = 2;
  p.video.source = source;
  p.video.frame_rate = rate_hz;  // faster than real time: the test need not wait 3 s
  return p;
}

TEST(CameraPublisher, FramesOfAVideoFileReachTheImageChannelAsTheSimulatorsDo) {
  const config::CameraParams camera;
  const cv::Vec3b red = BgrOf(130, 128, 198);
  const cv::Mat scene = OmniScene(camera, {}, 1.0, red);
  const std::string path = WriteVideo("frames.avi", scene, 64);
  agents::Bus bus("memq://");
  agents::WallClock clock;
  FrameSink sink(bus, 2);
  std::atomic<int> ended{0};
  CameraPublisher publisher(bus, clock, Params(path), [&] { ++ended; });
  EXPECT_TRUE(publisher.is_file());
  bus.Start();
  publisher.Start();
  ASSERT_TRUE(WaitFor([&] { return ended.load() == 1 && sink.Pump() == 64; }));
  publisher.Stop();
  bus.Stop();
  const auto frames = sink.frames();
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].tick, static_cast<int64_t>(i));
    EXPECT_EQ(frames[i].robot, 2);
    EXPECT_EQ(frames[i].width, 640);
    EXPECT_EQ(frames[i].height, 480);
    EXPECT_EQ(frames[i].format, +omniform_msgs::frame_t::FORMAT_YUYV);
    EXPECT_EQ(frames[i].size, 640 * 480 * 2);
    if (i > 0) {
      EXPECT_GE(frames[i].utime, frames[i - 1].utime);
    }
  }
  // The pixels are the video's: the collar's centre pixel back in YUV, within
  // MJPG's error on a flat patch (a few grey levels; 12 allows chroma
  // subsampling near the edge of the band).
  const vision::CatadioptricCamera model(camera);
  const auto centre = model.Project({1.0 - 0.1, 0.0, 0.20 - 0.40});
  ASSERT_TRUE(centre.has_value());
  const int u = static_cast<int>(std::lround(centre->x())) & ~1;
  const int v = static_cast<int>(std::lround(centre->y()));
  const uint8_t* pair = frames[10].data.data() + (static_cast<size_t>(v) * 640 + static_cast<size_t>(u)) * 2;
  EXPECT_NEAR(pair[0], 130, 12);  // Y
  EXPECT_NEAR(pair[1], 128, 12);  // U
  EXPECT_NEAR(pair[3], 198, 12);  // V
  EXPECT_EQ(publisher.stats().published, 64u);
  EXPECT_TRUE(publisher.stats().end_of_stream);
  std::filesystem::remove(path);
}

TEST(CameraPublisher, WrongSizedFramesAreRefusedOrResized) {
  const cv::Mat small(240, 320, CV_8UC3, cv::Scalar(30, 30, 30));
  const std::string path = WriteVideo("small.avi", small, 8);
  for (const config::FrameSizePolicy policy : {config::FrameSizePolicy::kRefuse, config::FrameSizePolicy::kResize}) {
    agents::Bus bus("memq://");
    agents::WallClock clock;
    FrameSink sink(bus, 2);
    Lines lines;
    std::atomic<int> ended{0};
    CameraPublisherParams params = Params(path);
    params.video.size_mismatch = policy;
    CameraPublisher publisher(bus, clock, params, [&] { ++ended; }, lines.sink());
    bus.Start();
    publisher.Start();
    ASSERT_TRUE(WaitFor([&] { return ended.load() == 1; }));
    publisher.Stop();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    bus.Stop();
    const CameraPublisherStats stats = publisher.stats();
    EXPECT_EQ(stats.frames_read, 8u);
    std::lock_guard lock(lines.mutex);
    ASSERT_GE(lines.lines.size(), 1u);
    if (policy == config::FrameSizePolicy::kRefuse) {
      EXPECT_EQ(stats.refused, 8u);
      EXPECT_EQ(sink.Pump(), 0u);
      EXPECT_THAT(lines.lines[0], ::testing::HasSubstr("gives 320x240 frames, robot 2's camera is configured 640x480: refusing"));
    } else {
      EXPECT_EQ(stats.resized, 8u);
      ASSERT_EQ(sink.Pump(), 8u);
      EXPECT_EQ(sink.frames()[0].width, 640);
      EXPECT_THAT(lines.lines[0], ::testing::HasSubstr("resizing"));
    }
    // Said once, however many frames: the size line and the end-of-file line.
    EXPECT_EQ(lines.lines.size(), 2u);
  }
  std::filesystem::remove(path);
}

TEST(CameraPublisher, LoopStartsTheFileAgain) {
  const cv::Mat image(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
  const std::string path = WriteVideo("loop.avi", image, 8);
  agents::Bus bus("memq://");
  agents::WallClock clock;
  FrameSink sink(bus, 2);
  std::atomic<int> ended{0};
  CameraPublisherParams params = Params(path);
  params.video.loop = true;
  CameraPublisher publisher(bus, clock, params, [&] { ++ended; });
  bus.Start();
  publisher.Start();
  ASSERT_TRUE(WaitFor([&] { return sink.Pump() >= 20; }));
  publisher.Stop();
  bus.Stop();
  EXPECT_EQ(ended.load(), 0);
  EXPECT_GE(publisher.stats().loops, 2u);
  const auto frames = sink.frames();
  for (size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(frames[i].tick, static_cast<int64_t>(i));  // ticks go on
  std::filesystem::remove(path);
}

TEST(CameraPublisher, JpegFramesForUdpm) {
  const cv::Mat image(480, 640, CV_8UC3, cv::Scalar(40, 90, 140));
  const std::string path = WriteVideo("jpeg.avi", image, 4);
  agents::Bus bus("memq://");
  agents::WallClock clock;
  FrameSink sink(bus, 2);
  CameraPublisherParams params = Params(path);
  params.jpeg = true;
  CameraPublisher publisher(bus, clock, params);
  bus.Start();
  publisher.Start();
  ASSERT_TRUE(WaitFor([&] { return sink.Pump() == 4; }));
  publisher.Stop();
  bus.Stop();
  const omniform_msgs::frame_t frame = sink.frames()[0];
  EXPECT_EQ(frame.format, +omniform_msgs::frame_t::FORMAT_JPEG);
  EXPECT_LT(frame.size, 64 * 1024);  // fits one datagram
  const cv::Mat decoded = cv::imdecode(frame.data, cv::IMREAD_COLOR);
  EXPECT_EQ(decoded.cols, 640);
  EXPECT_EQ(decoded.rows, 480);
  std::filesystem::remove(path);
}

// Parameters made in code get the config's range for the JPEG quality
// (bridge.video.jpeg_quality, [1, 100]), not libjpeg's silent clamp.
TEST(CameraPublisher, AJpegQualityOutsideOneToHundredIsABadArgument) {
  const cv::Mat image(480, 640, CV_8UC3, cv::Scalar(40, 90, 140));
  const std::string path = WriteVideo("quality.avi", image, 1);
  agents::Bus bus("memq://");
  agents::WallClock clock;
  for (const int quality : {0, 101}) {
    CameraPublisherParams params = Params(path);
    params.jpeg = true;
    params.video.jpeg_quality = quality;
    try {
      CameraPublisher publisher(bus, clock, params);
      ADD_FAILURE() << "jpeg_quality " << quality << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("jpeg_quality " + std::to_string(quality) + " is not in [1, 100]"),
                std::string::npos)
          << e.what();
    }
  }
  std::filesystem::remove(path);
}

TEST(CameraPublisher, AnUnreadableSourceIsABadArgument) {
  const std::string path = TempPath("not_a_video.avi");
  { std::ofstream(path) << "not a video"; }
  EXPECT_THROW(CameraPublisher(*std::make_unique<agents::Bus>("memq://"), *std::make_unique<agents::WallClock>(),
                               Params(path)),
               std::invalid_argument);
  std::filesystem::remove(path);
}

TEST(CameraPublisher, FramesReachTheColorBlobExtractorAndGiveTheTeammate) {
  const config::ScenarioConfig scenario =
      config::LoadScenarioConfig(std::string(OMNIFORM_SOURCE_DIR) + "/configs/clodbuster_bridge.yaml");
  // Robot 2 (the bridge's truck) sees robot 1's red collar 1 m ahead.
  const config::ColorConfig& red = scenario.colors[0];
  ASSERT_EQ(red.name, "red");
  const cv::Vec3b bgr = BgrOf((red.y[0] + red.y[1]) / 2, (red.u[0] + red.u[1]) / 2, (red.v[0] + red.v[1]) / 2);
  const cv::Mat scene = OmniScene(scenario.Robot(2).camera, scenario.Robot(1).collar, 1.0, bgr);
  const std::string path = WriteVideo("collar.avi", scene, 16);

  agents::Bus bus("memq://");
  agents::WallClock clock;
  vision::ColorBlobExtractor extractor(bus, clock, scenario, 2);
  std::mutex mutex;
  std::vector<omniform_msgs::detections_t> detections;
  auto mailbox = std::make_shared<agents::Mailbox>();
  const auto id = bus.Subscribe<omniform_msgs::detections_t>(messages::RobotChannel(2, messages::kDetections), mailbox,
                                             [&](const omniform_msgs::detections_t& d) {
                                               std::lock_guard lock(mutex);
                                               detections.push_back(d);
                                             });
  std::atomic<int> ended{0};
  CameraPublisher publisher(bus, clock, Params(path, 20), [&] { ++ended; });  // real time: the extractor keeps up
  bus.Start();
  extractor.Start();
  publisher.Start();
  ASSERT_TRUE(WaitFor([&] {
    agents::Mailbox::Item item;
    while (mailbox->Wait(&item, std::chrono::steady_clock::now()) == agents::Mailbox::WaitResult::kItem) item.run();
    std::lock_guard lock(mutex);
    return ended.load() == 1 && detections.size() >= 8;
  }));
  publisher.Stop();
  extractor.Stop();
  bus.Unsubscribe(id);
  mailbox->Close();
  bus.Stop();
  std::lock_guard lock(mutex);
  int seen = 0;
  double range_sum = 0, bearing_sum = 0;
  for (const omniform_msgs::detections_t& d : detections) {
    EXPECT_FALSE(d.frame_rejected) << "tick " << d.tick;
    for (const omniform_msgs::detection_t& one : d.detections) {
      EXPECT_EQ(one.teammate, 1);
      // Straight ahead at 1 m: bearing within 2° (a pixel at this radius is
      // ~0.5°), range within 10 % (MJPG blurs the band's edges by a pixel or
      // two, the range comes from the band's radial extent).
      EXPECT_NEAR(one.bearing, 0.0, 2.0 * M_PI / 180);
      EXPECT_NEAR(one.range, 1.0, 0.1);
      ++seen;
      range_sum += one.range;
      bearing_sum += one.bearing;
    }
  }
  std::printf("%d detections of the collar at 1 m, 0 deg: mean range %.3f m, mean bearing %.2f deg\n", seen,
              range_sum / std::max(seen, 1), bearing_sum / std::max(seen, 1) * 180 / M_PI);
  EXPECT_GE(seen, 8);
  EXPECT_EQ(extractor.counters().rejected(), 0u);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace omniform::bridge
