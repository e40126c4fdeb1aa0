#pragma once
// ColorBlobExtractor: the colour-segmentation logical sensor of §V as a live
// object — a thin agent over FramePerception (FrameDecoder,
// CorruptFrameDetector, TeammateDetector; docs/DESIGN.md "Vision").
//
// @system ColorBlobExtractor
// @input  R<robot>.IMAGE (frame_t: YUYV, BGR or JPEG), newest frame only
// @output R<robot>.DETECTIONS (detections_t), one per frame received
// @output (in-process) every frame perceived, to the robot's
//         EdgeObstacleDetector when ShareFramesWith named one
// @endsystem
//
// Every frame received gives one detections_t with the frame's utime, robot
// and tick. A frame the link corrupted (CorruptFrameDetector) or that cannot
// be read (empty, wrong size, bad buffer, unknown format, undecodable JPEG)
// gives frame_rejected = true and no detection, and is counted. Teammates
// are every other robot of the scenario, identified by their collar colour
// in the scenario's palette. The subscription keeps one frame waiting
// (SubscribeOptions{1}), so a slow extractor always works on the newest.
// With a detector to share with, each frame's PerceivedFrame (decoded image,
// verdict, teammates) is offered to it before the detections are published,
// so the frame is decoded, checked and segmented once for both agents.
// Units: as detection_t (metres, radians, pixels).

#include <string>

#include "omniform/agents/live_object.h"
#include "omniform/config/scenario_config.h"
#include "omniform/messages/messages.h"
#include "omniform/vision/frame_perception.h"
#include "omniform/vision/teammate_detector.h"

namespace omniform::vision {

class EdgeObstacleDetector;

class ColorBlobExtractor final : public agents::LiveObject {
 public:
  /// Throws std::invalid_argument when `robot` is not in `scenario` (and
  /// whatever the cores throw for its camera and palette).
  ColorBlobExtractor(agents::Bus& bus, agents::Clock& clock, const config::ScenarioConfig& scenario, int robot,
                     const TeammateDetectorParams& detector_params = {},
                     const CorruptFrameParams& corrupt_params = {});
  ~ColorBlobExtractor() override;

  /// Offers every frame perceived from now on to `detector` (which must
  /// take its frames from the extractor: FrameSource::kExtractor, same
  /// robot, and outlive this agent's Stop()). Call before Start(). Throws
  /// std::invalid_argument for a detector that subscribes to the images
  /// itself or serves another robot.
  void ShareFramesWith(EdgeObstacleDetector& detector);

  const FrameCounters& counters() const { return counters_; }

 private:
  void OnFrame(const omniform_msgs::frame_t& frame);

  int robot_;
  std::string output_channel_;
  FramePerception perception_;
  EdgeObstacleDetector* share_with_ = nullptr;
  FrameCounters counters_;
};

}  // namespace omniform::vision
