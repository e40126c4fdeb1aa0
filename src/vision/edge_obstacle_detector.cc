#include "omniform/vision/edge_obstacle_detector.h"

#include <cmath>
#include <stdexcept>

namespace omniform::vision {

EdgeObstacleDetector::EdgeObstacleDetector(agents::Bus& bus, agents::Clock& clock,
                                           const config::ScenarioConfig& scenario, int robot,
                                           const ObstacleDetectorParams& obstacle_params,
                                           const TeammateDetectorParams& detector_params,
                                           const CorruptFrameParams& corrupt_params)
    : LiveObject("edge_obstacle_detector_R" + std::to_string(robot), bus, clock),
      output_channel_(messages::RobotChannel(robot, messages::kObstacle)),
      decoder_(scenario.RobotOrThrow(robot).camera.width, scenario.RobotOrThrow(robot).camera.height),
      corrupt_(scenario.RobotOrThrow(robot).camera, corrupt_params),
      teammates_(scenario.RobotOrThrow(robot).camera, scenario.colors, TeammatesOf(scenario, robot), detector_params),
      obstacles_(scenario.RobotOrThrow(robot), obstacle_params) {
  Subscribe<omniform_msgs::frame_t>(
      messages::RobotChannel(robot, messages::kImage), [this](const omniform_msgs::frame_t& frame) { OnFrame(frame); },
      agents::SubscribeOptions{1});
}

EdgeObstacleDetector::~EdgeObstacleDetector() { Stop(); }

void EdgeObstacleDetector::OnFrame(const omniform_msgs::frame_t& frame) {
  ImageView view;
  if (!AcceptFrame(decoder_, corrupt_, frame, counters_, &view)) return;
  teammate_points_.clear();
  if (teammates_.Detect(view, &detections_) == ImageStatus::kOk) {
    for (const Detection& d : detections_) {
      teammate_points_.emplace_back(d.range * std::cos(d.bearing), d.range * std::sin(d.bearing));
    }
  }
  ObstacleReading reading;
  if (obstacles_.Detect(view, teammate_points_, &reading) != FrameStatus::kOk) {
    counters_.malformed.fetch_add(1);
    return;
  }
  omniform_msgs::obstacle_t out{};
  out.utime = frame.utime;
  out.robot = frame.robot;
  out.tick = frame.tick;
  out.valid = reading.valid;
  out.nearest_x = reading.nearest.x();
  out.nearest_y = reading.nearest.y();
  out.distance = reading.distance;
  out.direction = reading.direction;
  out.collision = reading.collision;
  Publish(output_channel_, out);
}

}  // namespace omniform::vision
