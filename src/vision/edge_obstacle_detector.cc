#include "omniform/vision/edge_obstacle_detector.h"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "omniform/controllers/config_adapters.h"

namespace omniform::vision {

namespace {

// The caller's parameters, plus the grasp regions of the objects the config
// declares carried (ObstacleDetectorParams::carried_regions), unless the
// caller gave regions of its own.
ObstacleDetectorParams WithCarriedObjects(ObstacleDetectorParams params, const config::ScenarioConfig& scenario,
                                          int robot) {
  if (params.carried_regions.empty()) params.carried_regions = CarriedObjectRegions(scenario, robot);
  return params;
}

}  // namespace

EdgeObstacleDetector::EdgeObstacleDetector(agents::Bus& bus, agents::Clock& clock,
                                           const config::ScenarioConfig& scenario, int robot,
                                           const ObstacleDetectorParams& obstacle_params,
                                           const TeammateDetectorParams& detector_params,
                                           const CorruptFrameParams& corrupt_params, FrameSource source)
    : LiveObject("edge_obstacle_detector_R" + std::to_string(robot), bus, clock),
      robot_(robot),
      source_(source),
      output_channel_(messages::RobotChannel(robot, messages::kObstacle)),
      obstacles_(scenario.RobotOrThrow(robot), WithCarriedObjects(obstacle_params, scenario, robot)),
      commands_(std::llround(scenario.estimators.stale_input_age * 1e6)),
      motion_(controllers::TruckLimitsFromConfig(scenario.RobotOrThrow(robot).truck)) {
  Subscribe<omniform_msgs::command_t>(messages::RobotChannel(robot, messages::kCommand),
                                      [this](const omniform_msgs::command_t& c) { OnCommand(c); });
  if (source == FrameSource::kImage) {
    perception_.emplace(scenario, robot, detector_params, corrupt_params);
    Subscribe<omniform_msgs::frame_t>(
        messages::RobotChannel(robot, messages::kImage),
        [this](const omniform_msgs::frame_t& frame) { OnFrame(frame); }, agents::SubscribeOptions{1});
  }
}

EdgeObstacleDetector::~EdgeObstacleDetector() { Stop(); }

void EdgeObstacleDetector::OnFrame(const omniform_msgs::frame_t& frame) {
  // Used only within this handler, so the pixels may stay where they are.
  Handle(*perception_->Perceive(frame, FramePerception::Pixels::kBorrowed, counters_));
}

void EdgeObstacleDetector::OnCommand(const omniform_msgs::command_t& command) {
  if (command.robot != robot_ || !std::isfinite(command.v) || !std::isfinite(command.omega)) return;
  commands_.Add(command.utime, {command.v, command.omega});
  if (has_frame_time_) commands_.ForgetBefore(last_frame_utime_);
}

void EdgeObstacleDetector::OfferFrame(std::shared_ptr<const PerceivedFrame> frame) {
  bool wake;
  {
    std::lock_guard lock(offered_mutex_);
    wake = offered_ == nullptr;  // otherwise a wake-up is already on its way and takes the newer frame
    offered_ = std::move(frame);
  }
  if (wake) Post([this] { TakeOffered(); });
}

void EdgeObstacleDetector::TakeOffered() {
  std::shared_ptr<const PerceivedFrame> frame;
  {
    std::lock_guard lock(offered_mutex_);
    frame = std::move(offered_);
    offered_ = nullptr;
  }
  if (frame) Handle(*frame);
}

void EdgeObstacleDetector::Handle(const PerceivedFrame& frame) {
  CountVerdict(frame, counters_);
  if (!frame.accepted()) return;
  teammate_points_.clear();
  for (const Detection& d : frame.teammates) {
    teammate_points_.emplace_back(d.range * std::cos(d.bearing), d.range * std::sin(d.bearing));
  }
  ObstacleReading reading;
  if (obstacles_.Detect(frame.image, teammate_points_, &reading) != FrameStatus::kOk) {
    counters_.malformed.fetch_add(1);
    return;
  }
  // The robot's own motion since the last frame read (none before the first,
  // or for a frame not newer than it).
  estimators::CommandPieces pieces;
  if (has_frame_time_ && frame.utime > last_frame_utime_) pieces = commands_.Pieces(last_frame_utime_, frame.utime);
  if (!has_frame_time_ || frame.utime > last_frame_utime_) {
    has_frame_time_ = true;
    last_frame_utime_ = frame.utime;
  }
  reading = memory_.Update(obstacles_, reading, motion_.Travel(pieces));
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
