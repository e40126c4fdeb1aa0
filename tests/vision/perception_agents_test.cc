// Wiring of the perception agents over memq://: a rendered frame in on
// R1.IMAGE, detections and the obstacle reading out; corrupt and unreadable
// frames rejected, never a crash.
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

#include "agents/test_util.h"
#include "omniform/agents/bus.h"
#include "omniform/agents/clock.h"
#include "omniform/vision/color_blob_extractor.h"
#include "omniform/vision/edge_obstacle_detector.h"
#include "vision/perception_collector.h"
#include "vision/rendered_scene_util.h"

namespace omniform::vision {
namespace {

using omniform::testing::WaitFor;
using testing::Collector;

class PerceptionAgents : public ::testing::Test {
 protected:
  PerceptionAgents()
      : scenario_(Scenario()),
        world_(scenario_),
        renderer_(scenario_),
        extractor_(bus_, clock_, scenario_, 1),
        obstacles_(bus_, clock_, scenario_, 1),
        collector_(bus_, clock_) {
    bus_.Start();
    collector_.Start();
    extractor_.Start();
    obstacles_.Start();
  }
  ~PerceptionAgents() override {
    obstacles_.Stop();
    extractor_.Stop();
    collector_.Stop();
    bus_.Stop();
  }

  static config::ScenarioConfig Scenario() {
    config::ScenarioConfig scenario = testing::Scenario({{0.0, 0.0, 0.0}, {1.2, 0.5, 0.3}, {-0.6, -1.0, 1.0}}, 4);
    scenario.obstacles.push_back(testing::Box(-0.9, 0.6, 0.0, 0.3, 0.3));  // nearest corner 0.75 m at (-0.75, 0.45)
    return scenario;
  }

  // A frame of robot 1 with the corruption `wanted`, stamped.
  omniform_msgs::frame_t Frame(sim::Corruption wanted, int64_t from_tick = 0) {
    for (int64_t tick = from_tick; tick < from_tick + 1000; ++tick) {
      if (renderer_.CorruptionOf(1, tick) != wanted) continue;
      omniform_msgs::frame_t frame;
      renderer_.Render(1, world_, tick, &frame);
      frame.robot = 1;
      frame.tick = tick;
      frame.utime = 50000 * tick + 7;
      return frame;
    }
    ADD_FAILURE() << "no frame with corruption " << sim::ToString(wanted);
    return {};
  }

  // Publishes `frame`, waits for its detections_t (and, if `obstacle`, for
  // its obstacle_t), returns the detections_t.
  omniform_msgs::detections_t RoundTrip(const omniform_msgs::frame_t& frame, bool obstacle) {
    const std::size_t detections = collector_.detections().size(), obstacles = collector_.obstacles().size();
    const uint64_t seen = obstacles_.counters().frames.load();
    EXPECT_TRUE(bus_.Publish("R1.IMAGE", frame));
    EXPECT_TRUE(WaitFor([&] { return collector_.detections().size() > detections; }));
    if (obstacle) {
      EXPECT_TRUE(WaitFor([&] { return collector_.obstacles().size() > obstacles; }));
    } else {
      EXPECT_TRUE(WaitFor([&] { return obstacles_.counters().frames.load() > seen; }));
      // Nothing published from the rejected frame: the agent handles frames
      // one at a time, in order, so when a clean frame sent after it is the
      // next obstacle_t to arrive, none came before it (however slow the
      // delivery).
      const omniform_msgs::detections_t of_frame = collector_.detections().back();
      const std::size_t detections_then = collector_.detections().size();
      // A clean frame of a tick not sent before (a frame with the pixels of
      // the last one checked would be rejected as frozen).
      const omniform_msgs::frame_t control =
          Frame(sim::Corruption::kNone, std::max<int64_t>(frame.tick + 1, next_control_tick_));
      next_control_tick_ = control.tick + 1;
      EXPECT_TRUE(bus_.Publish("R1.IMAGE", control));
      EXPECT_TRUE(WaitFor([&] { return collector_.obstacles().size() > obstacles; }));
      EXPECT_EQ(collector_.obstacles().size(), obstacles + 1) << "nothing published from a rejected frame";
      EXPECT_EQ(collector_.obstacles().back().tick, control.tick) << "nothing published from a rejected frame";
      EXPECT_TRUE(WaitFor([&] { return collector_.detections().size() > detections_then; }));
      return of_frame;
    }
    return collector_.detections().back();
  }

  int64_t next_control_tick_ = 0;
  config::ScenarioConfig scenario_;
  sim::SimWorld world_;
  sim::OmniRenderer renderer_;
  agents::Bus bus_{"memq://"};
  agents::WallClock clock_;
  ColorBlobExtractor extractor_;
  EdgeObstacleDetector obstacles_;
  Collector collector_;
};

void ExpectTeammatesTwoAndThree(const omniform_msgs::detections_t& d) {
  ASSERT_FALSE(d.frame_rejected);
  ASSERT_EQ(d.num_detections, 2);
  EXPECT_EQ(d.detections[0].teammate, 2);
  EXPECT_EQ(d.detections[1].teammate, 3);
  // Robot 2 at (1.2, 0.5): 1.3 m at 22.6°, within the 3 % and 1°.
  EXPECT_NEAR(d.detections[0].range, 1.3, 0.04);
  EXPECT_NEAR(d.detections[0].bearing, std::atan2(0.5, 1.2), 0.02);
}

TEST_F(PerceptionAgents, CleanFrameGivesDetectionsAndTheObstacle) {
  const omniform_msgs::frame_t frame = Frame(sim::Corruption::kNone);
  const omniform_msgs::detections_t d = RoundTrip(frame, true);
  EXPECT_EQ(d.utime, frame.utime);
  EXPECT_EQ(d.robot, 1);
  EXPECT_EQ(d.tick, frame.tick);
  ExpectTeammatesTwoAndThree(d);
  const omniform_msgs::obstacle_t o = collector_.obstacles().back();
  EXPECT_EQ(o.utime, frame.utime);
  EXPECT_EQ(o.tick, frame.tick);
  ASSERT_TRUE(o.valid);
  EXPECT_NEAR(o.distance, std::hypot(0.75, 0.45), 0.05) << "the box, not the teammates";
  EXPECT_FALSE(o.collision);
  EXPECT_EQ(extractor_.counters().rejected(), 0u);
}

TEST_F(PerceptionAgents, CorruptFramesAreRejectedAndCounted) {
  int sent = 0;
  for (const sim::Corruption kind : {sim::Corruption::kTearing, sim::Corruption::kSnow,
                                     sim::Corruption::kColorBleeding, sim::Corruption::kLostSync}) {
    const omniform_msgs::detections_t d = RoundTrip(Frame(kind), false);
    EXPECT_TRUE(d.frame_rejected) << sim::ToString(kind);
    EXPECT_EQ(d.num_detections, 0);
    ++sent;
  }
  EXPECT_EQ(extractor_.counters().corrupt.load(), static_cast<uint64_t>(sent));
  // The detector works on its own thread; RoundTrip waited for the extractor only.
  EXPECT_TRUE(WaitFor([&] { return obstacles_.counters().corrupt.load() == static_cast<uint64_t>(sent); }));
}

TEST_F(PerceptionAgents, BgrAndJpegFramesGiveTheSameTeammates) {
  omniform_msgs::frame_t frame = Frame(sim::Corruption::kNone);
  const cv::Mat yuyv(480, 640, CV_8UC2, frame.data.data());
  cv::Mat bgr;
  cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
  omniform_msgs::frame_t as_bgr = frame;
  as_bgr.format = omniform_msgs::frame_t::FORMAT_BGR;
  as_bgr.data.assign(bgr.data, bgr.data + bgr.total() * bgr.elemSize());
  as_bgr.size = static_cast<int32_t>(as_bgr.data.size());
  ExpectTeammatesTwoAndThree(RoundTrip(as_bgr, true));
  EXPECT_NEAR(collector_.obstacles().back().distance, std::hypot(0.75, 0.45), 0.05);

  std::vector<uint8_t> jpeg;
  ASSERT_TRUE(cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, 90}));
  omniform_msgs::frame_t as_jpeg = frame;
  as_jpeg.format = omniform_msgs::frame_t::FORMAT_JPEG;
  as_jpeg.data = jpeg;
  as_jpeg.size = static_cast<int32_t>(jpeg.size());
  ExpectTeammatesTwoAndThree(RoundTrip(as_jpeg, true));
  EXPECT_NEAR(collector_.obstacles().back().distance, std::hypot(0.75, 0.45), 0.05);
  EXPECT_EQ(extractor_.counters().rejected(), 0u);
}

TEST_F(PerceptionAgents, UnreadableFramesGiveARejectedFrameNeverACrash) {
  omniform_msgs::frame_t wrong_size = Frame(sim::Corruption::kNone);
  wrong_size.width = 320;
  wrong_size.height = 240;
  omniform_msgs::frame_t short_buffer = Frame(sim::Corruption::kNone);
  short_buffer.data.resize(1000);
  short_buffer.size = 1000;
  omniform_msgs::frame_t garbage_jpeg = short_buffer;
  garbage_jpeg.format = omniform_msgs::frame_t::FORMAT_JPEG;
  omniform_msgs::frame_t unknown = Frame(sim::Corruption::kNone);
  unknown.format = 42;
  omniform_msgs::frame_t empty{};
  omniform_msgs::frame_t small_jpeg{};
  cv::Mat tiny(10, 20, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::imencode(".jpg", tiny, small_jpeg.data);
  small_jpeg.size = static_cast<int32_t>(small_jpeg.data.size());
  small_jpeg.width = 640;
  small_jpeg.height = 480;
  small_jpeg.format = omniform_msgs::frame_t::FORMAT_JPEG;
  int sent = 0;
  for (const omniform_msgs::frame_t* frame : {&wrong_size, &short_buffer, &garbage_jpeg, &unknown, &empty, &small_jpeg}) {
    const omniform_msgs::detections_t d = RoundTrip(*frame, false);
    EXPECT_TRUE(d.frame_rejected) << "frame " << sent;
    EXPECT_EQ(d.num_detections, 0);
    ++sent;
  }
  EXPECT_EQ(extractor_.counters().malformed.load(), static_cast<uint64_t>(sent));
  EXPECT_TRUE(WaitFor([&] { return obstacles_.counters().malformed.load() == static_cast<uint64_t>(sent); }));
  EXPECT_EQ(extractor_.handler_errors(), 0u);
  EXPECT_EQ(obstacles_.handler_errors(), 0u);
}

TEST(PerceptionAgentsConstruction, RobotNotInTheScenarioIsRefused) {
  const config::ScenarioConfig scenario = testing::Scenario({{0.0, 0.0, 0.0}});
  agents::Bus bus("memq://");
  agents::WallClock clock;
  try {
    ColorBlobExtractor extractor(bus, clock, scenario, 3);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("robot 3"), std::string::npos);
  }
}

}  // namespace
}  // namespace omniform::vision
