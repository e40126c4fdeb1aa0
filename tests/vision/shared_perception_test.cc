// docs/DESIGN.md "Vision": a robot's frame is decoded, checked
// and segmented once. The two perception agents as RobotNode composes them
// (the extractor shares what it perceived with the obstacle detector)
// against the same agents run apart, on the same frames.
#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <tuple>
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

// The robot's two agents as RobotNode composes them: the extractor
// perceives each frame once and shares it with the obstacle detector
// (FrameSource::kExtractor). Against the agents run apart (each perceiving
// every frame itself) on another bus, with the same frames: the same
// messages, field by field, and each frame decoded, checked and segmented once.
class SharedPerception : public ::testing::Test {
 protected:
  SharedPerception()
      : scenario_(PerceptionAgentsScenario()),
        world_(scenario_),
        renderer_(scenario_),
        apart_extractor_(apart_bus_, clock_, scenario_, 1),
        apart_obstacles_(apart_bus_, clock_, scenario_, 1),
        apart_collector_(apart_bus_, clock_),
        shared_extractor_(shared_bus_, clock_, scenario_, 1),
        shared_obstacles_(shared_bus_, clock_, scenario_, 1, {}, {}, {}, FrameSource::kExtractor),
        shared_collector_(shared_bus_, clock_) {
    shared_extractor_.ShareFramesWith(shared_obstacles_);
    for (agents::Bus* bus : {&apart_bus_, &shared_bus_}) bus->Start();
    for (agents::LiveObject* agent : std::initializer_list<agents::LiveObject*>{
             &apart_collector_, &apart_obstacles_, &apart_extractor_, &shared_collector_, &shared_obstacles_,
             &shared_extractor_}) {
      agent->Start();
    }
  }
  ~SharedPerception() override {
    for (agents::LiveObject* agent : std::initializer_list<agents::LiveObject*>{
             &shared_extractor_, &shared_obstacles_, &shared_collector_, &apart_extractor_, &apart_obstacles_,
             &apart_collector_}) {
      agent->Stop();
    }
    shared_bus_.Stop();
    apart_bus_.Stop();
  }

  static config::ScenarioConfig PerceptionAgentsScenario() {
    config::ScenarioConfig scenario = testing::Scenario({{0.0, 0.0, 0.0}, {1.2, 0.5, 0.3}, {-0.6, -1.0, 1.0}}, 4);
    scenario.obstacles.push_back(testing::Box(-0.9, 0.6, 0.0, 0.3, 0.3));
    return scenario;
  }

  // Sends `frame` on both buses and waits until both extractors answered
  // and both detectors published their reading (`clean`) or counted it.
  void Send(const omniform_msgs::frame_t& frame, bool clean) {
    for (auto [bus, collector, obstacles] : {std::tuple{&apart_bus_, &apart_collector_, &apart_obstacles_},
                                             std::tuple{&shared_bus_, &shared_collector_, &shared_obstacles_}}) {
      const std::size_t answered = collector->detections().size(), readings = collector->obstacles().size();
      const uint64_t seen = obstacles->counters().frames.load();
      ASSERT_TRUE(bus->Publish("R1.IMAGE", frame));
      ASSERT_TRUE(WaitFor([&] { return collector->detections().size() > answered; }));
      if (clean) {
        ASSERT_TRUE(WaitFor([&] { return collector->obstacles().size() > readings; }));
      } else {
        ASSERT_TRUE(WaitFor([&] { return obstacles->counters().frames.load() > seen; }));
      }
    }
  }

  config::ScenarioConfig scenario_;
  sim::SimWorld world_;
  sim::OmniRenderer renderer_;
  agents::Bus apart_bus_{"memq://"};
  agents::Bus shared_bus_{"memq://"};
  agents::WallClock clock_;
  ColorBlobExtractor apart_extractor_;
  EdgeObstacleDetector apart_obstacles_;
  Collector apart_collector_;
  ColorBlobExtractor shared_extractor_;
  EdgeObstacleDetector shared_obstacles_;
  Collector shared_collector_;
};

TEST_F(SharedPerception, SameMessagesAndEachFrameSegmentedOnce) {
  // Clean frames of three poses (YUYV, and one as BGR), and one of each corruption.
  std::vector<omniform_msgs::frame_t> frames;
  int accepted = 0;
  for (int64_t tick = 0; frames.size() < 9 && tick < 2000; ++tick) {
    const sim::Corruption kind = renderer_.CorruptionOf(1, tick);
    const bool clean = kind == sim::Corruption::kNone;
    if (kind == sim::Corruption::kDropped) continue;
    if (!clean && std::any_of(frames.begin(), frames.end(), [&](const omniform_msgs::frame_t& f) {
          return renderer_.CorruptionOf(1, f.tick) == kind;
        })) {
      continue;
    }
    if (clean && accepted >= 5) continue;
    config::ScenarioConfig placed = scenario_;
    placed.robots[0].start.theta = 0.2 * static_cast<double>(tick % 5);
    sim::SimWorld world(placed);
    omniform_msgs::frame_t frame;
    renderer_.Render(1, world, tick, &frame);
    frame.robot = 1;
    frame.tick = tick;
    frame.utime = 50000 * tick;
    accepted += clean;
    frames.push_back(frame);
  }
  ASSERT_EQ(frames.size(), 9u);
  {
    omniform_msgs::frame_t& f = frames[0];  // a clean one as BGR: converted by the extractor, handed over whole
    ASSERT_EQ(renderer_.CorruptionOf(1, f.tick), sim::Corruption::kNone);
    const cv::Mat yuyv(480, 640, CV_8UC2, f.data.data());
    cv::Mat bgr;
    cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
    f.format = omniform_msgs::frame_t::FORMAT_BGR;
    f.data.assign(bgr.data, bgr.data + bgr.total() * bgr.elemSize());
    f.size = static_cast<int32_t>(f.data.size());
  }
  for (const omniform_msgs::frame_t& frame : frames) {
    Send(frame, renderer_.CorruptionOf(1, frame.tick) == sim::Corruption::kNone);
  }

  const auto apart_d = apart_collector_.detections(), shared_d = shared_collector_.detections();
  ASSERT_EQ(apart_d.size(), frames.size());
  ASSERT_EQ(shared_d.size(), frames.size());
  int with_teammates = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(apart_d[i].tick, shared_d[i].tick);
    EXPECT_EQ(apart_d[i].frame_rejected, shared_d[i].frame_rejected);
    ASSERT_EQ(apart_d[i].num_detections, shared_d[i].num_detections);
    with_teammates += apart_d[i].num_detections == 2;
    for (int k = 0; k < apart_d[i].num_detections; ++k) {
      const auto &a = apart_d[i].detections[static_cast<std::size_t>(k)], &b = shared_d[i].detections[static_cast<std::size_t>(k)];
      EXPECT_EQ(a.teammate, b.teammate);
      EXPECT_EQ(a.bearing, b.bearing);
      EXPECT_EQ(a.range, b.range);
      EXPECT_EQ(a.range_sigma, b.range_sigma);
      EXPECT_EQ(a.area, b.area);
    }
  }
  EXPECT_EQ(with_teammates, accepted);
  const auto apart_o = apart_collector_.obstacles(), shared_o = shared_collector_.obstacles();
  ASSERT_EQ(apart_o.size(), static_cast<std::size_t>(accepted)) << "one reading per accepted frame";
  ASSERT_EQ(shared_o.size(), apart_o.size());
  for (std::size_t i = 0; i < apart_o.size(); ++i) {
    EXPECT_EQ(apart_o[i].tick, shared_o[i].tick);
    EXPECT_EQ(apart_o[i].valid, shared_o[i].valid);
    EXPECT_EQ(apart_o[i].distance, shared_o[i].distance);
    EXPECT_EQ(apart_o[i].direction, shared_o[i].direction);
    EXPECT_EQ(apart_o[i].nearest_x, shared_o[i].nearest_x);
    EXPECT_EQ(apart_o[i].collision, shared_o[i].collision);
    EXPECT_NEAR(shared_o[i].distance, std::hypot(0.75, 0.45), 0.05) << "the box, not the teammates";
  }

  const auto n = static_cast<uint64_t>(frames.size()), clean = static_cast<uint64_t>(accepted);
  // Apart: each agent decodes every frame and segments every clean one.
  EXPECT_EQ(apart_extractor_.counters().decoded.load(), n);
  EXPECT_EQ(apart_obstacles_.counters().decoded.load(), n);
  EXPECT_EQ(apart_extractor_.counters().segmented.load(), clean);
  EXPECT_EQ(apart_obstacles_.counters().segmented.load(), clean);
  // Shared: once per frame for the robot.
  EXPECT_EQ(shared_extractor_.counters().decoded.load(), n);
  EXPECT_EQ(shared_extractor_.counters().segmented.load(), clean);
  EXPECT_EQ(shared_obstacles_.counters().decoded.load(), 0u);
  EXPECT_EQ(shared_obstacles_.counters().segmented.load(), 0u);
  // Both count what they received and rejected alike.
  EXPECT_EQ(shared_obstacles_.counters().frames.load(), n);
  EXPECT_EQ(shared_obstacles_.counters().corrupt.load(), n - clean);
  EXPECT_EQ(apart_obstacles_.counters().corrupt.load(), n - clean);
  EXPECT_EQ(shared_extractor_.handler_errors() + shared_obstacles_.handler_errors(), 0u);
}

TEST(SharedPerceptionConstruction, SharingNeedsADetectorThatTakesTheExtractorsFrames) {
  const config::ScenarioConfig scenario = testing::Scenario({{0.0, 0.0, 0.0}, {1.0, 0.0, 0.0}});
  agents::Bus bus("memq://");
  agents::WallClock clock;
  ColorBlobExtractor extractor(bus, clock, scenario, 1);
  EdgeObstacleDetector subscribes_itself(bus, clock, scenario, 1);
  EXPECT_THROW(extractor.ShareFramesWith(subscribes_itself), std::invalid_argument);
  EdgeObstacleDetector other_robot(bus, clock, scenario, 2, {}, {}, {}, FrameSource::kExtractor);
  EXPECT_THROW(extractor.ShareFramesWith(other_robot), std::invalid_argument);
}

}  // namespace
}  // namespace omniform::vision
