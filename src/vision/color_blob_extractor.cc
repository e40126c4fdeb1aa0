#include "omniform/vision/color_blob_extractor.h"

#include <stdexcept>

#include "omniform/vision/edge_obstacle_detector.h"

namespace omniform::vision {

ColorBlobExtractor::ColorBlobExtractor(agents::Bus& bus, agents::Clock& clock, const config::ScenarioConfig& scenario,
                                       int robot, const TeammateDetectorParams& detector_params,
                                       const CorruptFrameParams& corrupt_params)
    : LiveObject("color_blob_extractor_R" + std::to_string(robot), bus, clock),
      robot_(robot),
      output_channel_(messages::RobotChannel(robot, messages::kDetections)),
      perception_(scenario, robot, detector_params, corrupt_params) {
  Subscribe<omniform_msgs::frame_t>(
      messages::RobotChannel(robot, messages::kImage), [this](const omniform_msgs::frame_t& frame) { OnFrame(frame); },
      agents::SubscribeOptions{1});
}

ColorBlobExtractor::~ColorBlobExtractor() { Stop(); }

void ColorBlobExtractor::ShareFramesWith(EdgeObstacleDetector& detector) {
  if (detector.Source() != FrameSource::kExtractor) {
    throw std::invalid_argument(name() + ": " + detector.name() +
                                " subscribes to the images itself (FrameSource::kImage); sharing would count every "
                                "frame twice");
  }
  if (detector.robot() != robot_) {
    throw std::invalid_argument(name() + ": " + detector.name() + " serves another robot");
  }
  share_with_ = &detector;
}

void ColorBlobExtractor::OnFrame(const omniform_msgs::frame_t& frame) {
  const std::shared_ptr<const PerceivedFrame> perceived = perception_.Perceive(
      frame, share_with_ != nullptr ? FramePerception::Pixels::kOwned : FramePerception::Pixels::kBorrowed, counters_);
  CountVerdict(*perceived, counters_);
  // The detector starts on the frame while the detections are packed.
  if (share_with_ != nullptr) share_with_->OfferFrame(perceived);
  omniform_msgs::detections_t out{};
  out.utime = frame.utime;
  out.robot = frame.robot;
  out.tick = frame.tick;
  out.frame_rejected = !perceived->accepted();
  out.num_detections = 0;
  for (const Detection& d : perceived->teammates) {
    omniform_msgs::detection_t m{};
    m.teammate = d.teammate;
    m.color = static_cast<int8_t>(d.color);
    m.bearing = d.bearing;
    m.range = d.range;
    m.bearing_sigma = d.bearing_sigma;
    m.range_sigma = d.range_sigma;
    m.centroid_u = static_cast<float>(d.centroid_u);
    m.centroid_v = static_cast<float>(d.centroid_v);
    m.area = d.area;
    m.quality = static_cast<float>(d.quality);
    out.detections.push_back(m);
  }
  out.num_detections = static_cast<int16_t>(out.detections.size());
  Publish(output_channel_, out);
}

}  // namespace omniform::vision
