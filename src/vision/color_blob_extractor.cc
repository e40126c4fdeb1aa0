#include "omniform/vision/color_blob_extractor.h"

#include <stdexcept>

namespace omniform::vision {

std::vector<Teammate> TeammatesOf(const config::ScenarioConfig& scenario, int robot) {
  std::vector<Teammate> teammates;
  for (const config::RobotConfig& other : scenario.robots) {
    if (other.id != robot) teammates.push_back({other.id, other.color, other.collar});
  }
  return teammates;
}

ColorBlobExtractor::ColorBlobExtractor(agents::Bus& bus, agents::Clock& clock, const config::ScenarioConfig& scenario,
                                       int robot, const TeammateDetectorParams& detector_params,
                                       const CorruptFrameParams& corrupt_params)
    : LiveObject("color_blob_extractor_R" + std::to_string(robot), bus, clock),

      output_channel_(messages::RobotChannel(robot, messages::kDetections)),
      decoder_(scenario.RobotOrThrow(robot).camera.width, scenario.RobotOrThrow(robot).camera.height),
      corrupt_(scenario.RobotOrThrow(robot).camera, corrupt_params),
      detector_(scenario.RobotOrThrow(robot).camera, scenario.colors, TeammatesOf(scenario, robot), detector_params) {
  Subscribe<omniform_msgs::frame_t>(
      messages::RobotChannel(robot, messages::kImage), [this](const omniform_msgs::frame_t& frame) { OnFrame(frame); },
      agents::SubscribeOptions{1});
}

ColorBlobExtractor::~ColorBlobExtractor() { Stop(); }

bool AcceptFrame(FrameDecoder& decoder, const CorruptFrameDetector& corrupt, const omniform_msgs::frame_t& frame,
                 FrameCounters& counters, ImageView* view) {
  counters.frames.fetch_add(1);
  if (decoder.Decode(frame, view) != FrameStatus::kOk) {
    counters.malformed.fetch_add(1);
    return false;
  }
  if (corrupt.Check(*view).rejected()) {
    counters.corrupt.fetch_add(1);
    return false;
  }
  return true;
}

void ColorBlobExtractor::OnFrame(const omniform_msgs::frame_t& frame) {
  omniform_msgs::detections_t out{};
  out.utime = frame.utime;
  out.robot = frame.robot;
  out.tick = frame.tick;
  out.frame_rejected = false;
  out.num_detections = 0;
  ImageView view;
  if (!AcceptFrame(decoder_, corrupt_, frame, counters_, &view)) {
    out.frame_rejected = true;
  } else if (detector_.Detect(view, &detections_) != ImageStatus::kOk) {
    counters_.malformed.fetch_add(1);  // cannot happen after Decode; counted, not trusted
    out.frame_rejected = true;
  } else {
    for (const Detection& d : detections_) {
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
  }
  Publish(output_channel_, out);
}

}  // namespace omniform::vision
