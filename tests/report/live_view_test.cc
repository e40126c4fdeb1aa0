// The live view's core (report/live_view.h, live_view_agent.h): the state kept
// per robot, the counters, and the image drawn from it, without a display.
#include "omniform/report/live_view.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <thread>

#include "omniform/agents/bus.h"
#include "omniform/agents/clock.h"
#include "omniform/report/live_view_agent.h"
#include "omniform/report/plot_canvas.h"

namespace omniform::report {
namespace {

std::shared_ptr<const LiveViewScene> ThreeRobots() {
  auto scene = std::make_shared<LiveViewScene>();
  scene->name = "three";
  scene->robots = {1, 2, 3};
  scene->starts = {{0.0, 0.0, 0.0}, {-1.0, 1.0, 0.0}, {-1.0, -1.0, 0.0}};
  return scene;
}

omniform_msgs::pose_truth_t Truth(int robot, double x, double y, double theta, int64_t utime = 1'000'000) {
  omniform_msgs::pose_truth_t truth{};
  truth.robot = robot;
  truth.utime = utime;
  truth.x = x;
  truth.y = y;
  truth.theta = theta;
  return truth;
}

omniform_msgs::mode_t Mode(int robot, const std::string& name, int64_t utime = 1'000'000) {
  omniform_msgs::mode_t mode{};
  mode.robot = robot;
  mode.utime = utime;
  mode.mode = name;
  return mode;
}

/// A solid BGR frame of `color`.
std::shared_ptr<const omniform_msgs::frame_t> SolidFrame(int robot, const cv::Vec3b& color, int64_t utime = 1'000'000) {
  auto frame = std::make_shared<omniform_msgs::frame_t>();
  frame->robot = robot;
  frame->utime = utime;
  frame->width = 64;
  frame->height = 48;
  frame->format = omniform_msgs::frame_t::FORMAT_BGR;
  for (int k = 0; k < frame->width * frame->height; ++k) {
    frame->data.insert(frame->data.end(), {color[0], color[1], color[2]});
  }
  frame->size = static_cast<int32_t>(frame->data.size());
  return frame;
}

cv::Vec3b Bgr(const cv::Scalar& s) {
  return {static_cast<uchar>(s[0]), static_cast<uchar>(s[1]), static_cast<uchar>(s[2])};
}

bool Near(const cv::Vec3b& a, const cv::Vec3b& b, int tolerance = 12) {
  for (int c = 0; c < 3; ++c) {
    if (std::abs(int(a[c]) - int(b[c])) > tolerance) return false;
  }
  return true;
}

/// Pixels within `rect` of `image` near `color`.
int CountColor(const cv::Mat& image, const cv::Rect& rect, const cv::Vec3b& color) {
  int count = 0;
  const cv::Rect clipped = rect & cv::Rect(0, 0, image.cols, image.rows);
  for (int v = clipped.y; v < clipped.y + clipped.height; ++v) {
    for (int u = clipped.x; u < clipped.x + clipped.width; ++u) count += Near(image.at<cv::Vec3b>(v, u), color, 30);
  }
  return count;
}

/// The pixel of a truck's body behind its centre (the heading line runs forward, the label up right).
cv::Vec3b BodyPixel(const cv::Mat& image, const VideoCanvas& canvas, double x, double y) {
  const cv::Point p = canvas.ToPixel(x - 0.12, y);
  if (!canvas.TopViewRect().contains(p)) return {0, 0, 0};  // outside the top view: no colour of a robot
  return image.at<cv::Vec3b>(p);
}

TEST(LiveView, DrawsEachRobotInItsColourAtItsPose) {
  LiveViewModel model(ThreeRobots());
  const double poses[3][2] = {{0.5, 0.2}, {-0.8, 1.3}, {-1.2, -0.9}};
  for (int id = 1; id <= 3; ++id) model.TakeTruth(Truth(id, poses[id - 1][0], poses[id - 1][1], 0.0), id);
  LiveViewRenderer renderer;
  const cv::Mat image = renderer.Draw(model.Take());
  ASSERT_NE(renderer.canvas(), nullptr);
  ASSERT_EQ(image.size(), renderer.canvas()->size());
  for (int id = 1; id <= 3; ++id) {
    EXPECT_TRUE(Near(BodyPixel(image, *renderer.canvas(), poses[id - 1][0], poses[id - 1][1]), Bgr(PaletteColor(id - 1))))
        << "robot " << id << " at " << BodyPixel(image, *renderer.canvas(), poses[id - 1][0], poses[id - 1][1]);
  }
  // Where no robot is: the floor's white.
  EXPECT_TRUE(Near(BodyPixel(image, *renderer.canvas(), 0.3, -0.6), cv::Vec3b(255, 255, 255)));
}

// The formation's desired places (TEAM.FORMATION, from the leader's pose) are
// drawn as the report video's crosses, in each follower's colour.
TEST(LiveView, DrawsTheFormationsDesiredPlaces) {
  const auto draw = [](bool with_formation) {
    LiveViewModel model(ThreeRobots());
    model.TakeTruth(Truth(1, 0.0, 0.0, 0.0), 1);
    model.TakeTruth(Truth(2, 1.2, 1.4, 0.0), 2);  // far from its place: the cross stands alone
    if (with_formation) {
      omniform_msgs::formation_t formation{};
      formation.num_robots = 3;
      formation.shape_x = {0.0, -0.8, -0.8};
      formation.shape_y = {0.0, 0.6, -0.6};
      formation.scale = 1.0;
      formation.utime = 1'000'000;
      model.TakeFormation(formation);
    }
    LiveViewRenderer renderer;
    const cv::Mat image = renderer.Draw(model.Take());
    const cv::Point p = renderer.canvas()->ToPixel(-0.8, 0.6);
    return CountColor(image, cv::Rect(p.x - 8, p.y - 8, 17, 17), Bgr(PaletteColor(1)));
  };
  EXPECT_EQ(draw(false), 0);
  EXPECT_GT(draw(true), 8) << "R2's cross at (-0.8, 0.6)";
}

TEST(LiveView, ShowsEachRobotsModeText) {
  LiveViewRenderer renderer;
  LiveViewModel without(ThreeRobots());
  const cv::Mat blank = renderer.Draw(without.Take());
  LiveViewModel with(ThreeRobots());
  with.TakeMode(Mode(2, "formation/SBC"), 2);
  const cv::Mat moded = LiveViewRenderer().Draw(with.Take());
  // The mode lines of video_canvas.cc: "R<id>  <mode>" at row 2 + index, 22 px apart, in the robot's colour.
  const cv::Rect line_of_r2(8, 3 * 22 - 18, 300, 24);
  const cv::Vec3b color = Bgr(PaletteColor(1));
  EXPECT_GT(CountColor(moded, line_of_r2, color), CountColor(blank, line_of_r2, color) + 40);
}

TEST(LiveView, InsetShowsTheFrameGivenAndNoFrameElsewhere) {
  LiveViewModel model(ThreeRobots());
  const cv::Vec3b green(0, 200, 0);
  model.TakeFrame(SolidFrame(2, green), 2);
  // A frame that does not decode (its size disagrees with its bytes): "no frame".
  auto broken = std::make_shared<omniform_msgs::frame_t>(*SolidFrame(3, green));
  broken->width = 100;
  model.TakeFrame(broken, 3);
  LiveViewRenderer renderer;
  const cv::Mat image = renderer.Draw(model.Take());
  const VideoCanvas& canvas = *renderer.canvas();
  const cv::Rect r2 = canvas.InsetRect(1), r1 = canvas.InsetRect(0), r3 = canvas.InsetRect(2);
  EXPECT_TRUE(Near(image.at<cv::Vec3b>(r2.y + r2.height / 2 + 20, r2.x + r2.width / 2), green));
  EXPECT_GT(CountColor(image, r2, green), r2.area() / 2);
  const cv::Vec3b no_frame(70, 70, 70);
  EXPECT_TRUE(Near(image.at<cv::Vec3b>(r1.y + r1.height - 6, r1.x + 6), no_frame));
  EXPECT_TRUE(Near(image.at<cv::Vec3b>(r3.y + r3.height - 6, r3.x + 6), no_frame));
  EXPECT_EQ(0, CountColor(image, r1, green));
}

TEST(LiveView, CountsUpdatesOverwrittenBeforeADrawAsDropped) {
  LiveViewModel model(ThreeRobots());
  for (int k = 0; k < 10; ++k) model.TakeTruth(Truth(1, 0.01 * k, 0.0, 0.0, 1'000'000 + 50'000 * k), 1);
  LiveViewSnapshot snapshot = model.Take();
  EXPECT_TRUE(snapshot.news);
  EXPECT_EQ(10u, snapshot.counters.received);
  EXPECT_EQ(1u, snapshot.counters.drawn);
  EXPECT_EQ(9u, snapshot.counters.dropped);
  ASSERT_TRUE(snapshot.robots[0].pose);
  EXPECT_DOUBLE_EQ(0.09, snapshot.robots[0].pose->x);  // the newest
  model.TakeTruth(Truth(1, 0.5, 0.0, 0.0, 2'000'000), 1);
  model.TakeMode(Mode(1, "formation/SBC", 2'000'000), 1);
  snapshot = model.Take();
  EXPECT_EQ(3u, snapshot.counters.drawn);
  EXPECT_EQ(9u, snapshot.counters.dropped);
  EXPECT_FALSE(model.Take().news);
  model.CountDropped(4);
  EXPECT_EQ(13u, model.counters().dropped);
  EXPECT_EQ(16u, model.counters().received);
}

TEST(LiveView, RejectsBadInputAndKeepsDrawing) {
  LiveViewModel model(ThreeRobots());
  model.TakeTruth(Truth(3, 1.0, 1.0, 0.0), 2);   // robot 3 on R2's channel
  model.TakeTruth(Truth(9, 1.0, 1.0, 0.0), 9);   // not in the scene
  model.TakeTruth(Truth(1, std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0), 1);
  model.TakeMode(Mode(0, "x"), 0);
  model.TakeFrame(nullptr, 1);
  omniform_msgs::run_info_t info{};
  info.config_text = "not: [a, scenario";  // the scene stays the one given
  model.TakeRunInfo(info);
  const LiveViewSnapshot snapshot = model.Take();
  EXPECT_EQ(5u, snapshot.counters.rejected);
  EXPECT_EQ(0u, snapshot.counters.received);
  ASSERT_EQ(3u, snapshot.robots.size());
  for (const LiveRobot& robot : snapshot.robots) EXPECT_FALSE(robot.pose);
  EXPECT_FALSE(LiveViewRenderer().Draw(snapshot).empty());

  // Without a scene, a SIM.RUN_INFO whose config does not load is rejected too.
  LiveViewModel bare;
  bare.TakeRunInfo(info);
  EXPECT_EQ(1u, bare.counters().rejected);
  EXPECT_EQ(nullptr, bare.Take().scene);
}

TEST(LiveView, WithoutTruthDrawsTeamPoseAndFollowsTheRobots) {
  LiveViewModel model;  // no scene: robots as they come
  LiveViewRenderer renderer;
  const cv::Mat waiting = renderer.Draw(model.Take());
  EXPECT_FALSE(waiting.empty());
  EXPECT_EQ(nullptr, renderer.canvas());

  omniform_msgs::team_pose_t team{};
  team.utime = 1'000'000;
  team.num_robots = 2;
  team.poses.resize(2);
  team.poses[0] = {1, true, 0.0, 0.0, 0.0, 0.01};
  team.poses[1] = {2, true, -1.0, 0.5, 0.0, 0.01};
  team.visible.assign(2, std::vector<int8_t>(2, 1));
  model.TakeTeamPose(team);
  cv::Mat image = renderer.Draw(model.Take());
  ASSERT_NE(nullptr, renderer.canvas());
  EXPECT_TRUE(Near(BodyPixel(image, *renderer.canvas(), -1.0, 0.5), Bgr(PaletteColor(1))));

  // Truth wins over TEAM.POSE from then on; a robot far away is followed.
  model.TakeTruth(Truth(2, 30.0, 20.0, 0.0, 1'050'000), 2);
  team.utime = 1'100'000;
  model.TakeTeamPose(team);
  const LiveViewSnapshot snapshot = model.Take();
  ASSERT_TRUE(snapshot.robots[1].pose);
  EXPECT_EQ(PoseSource::kTruth, snapshot.robots[1].pose_source);
  EXPECT_DOUBLE_EQ(30.0, snapshot.robots[1].pose->x);
  image = renderer.Draw(snapshot);
  EXPECT_TRUE(Near(BodyPixel(image, *renderer.canvas(), 30.0, 20.0), Bgr(PaletteColor(1))));
}

TEST(LiveViewAgent, TakesTheBusMessagesIntoTheModel) {
  agents::Bus bus("memq://");
  agents::WallClock clock;
  LiveViewModel model(ThreeRobots());
  LiveViewAgent agent(bus, clock, model, {1, 2, 3});
  bus.Start();
  agent.Start();
  bus.Publish(messages::RobotChannel(1, messages::kPoseTruth), Truth(1, 0.5, 0.0, 0.0));
  bus.Publish(messages::RobotChannel(2, messages::kMode), Mode(2, "formation/SBC"));
  bus.Publish(messages::RobotChannel(3, messages::kImage), *SolidFrame(3, cv::Vec3b(0, 0, 200)));
  bus.Publish(messages::RobotChannel(2, messages::kPoseTruth), Truth(3, 0.5, 0.0, 0.0));  // wrong robot
  omniform_msgs::sim_clock_t tick{};
  tick.utime = 1'000'000;
  tick.running = false;
  bus.Publish(messages::kSimClockChannel, tick);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while ((model.counters().received + model.counters().rejected < 4 || !model.Ended()) &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  agent.Stop();
  bus.Stop();
  EXPECT_TRUE(model.Ended());
  const LiveViewSnapshot snapshot = model.Take();
  EXPECT_EQ(3u, snapshot.counters.received);
  EXPECT_EQ(1u, snapshot.counters.rejected);
  ASSERT_EQ(3u, snapshot.robots.size());
  EXPECT_TRUE(snapshot.robots[0].pose);
  EXPECT_EQ("formation/SBC", snapshot.robots[1].mode);
  ASSERT_NE(nullptr, snapshot.robots[2].frame);
  EXPECT_EQ(64, snapshot.robots[2].frame->width);
}

}  // namespace
}  // namespace omniform::report
