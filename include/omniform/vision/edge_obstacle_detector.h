#pragma once
// EdgeObstacleDetector: the obstacle and collision detectors of §V as a live
// object — a thin agent over FrameDecoder, CorruptFrameDetector,
// TeammateDetector (to mask the teammates' trucks) and ObstacleDetector
// (issue 5 item 6).
//
// @system EdgeObstacleDetector
// @input  R<robot>.IMAGE (frame_t: YUYV, BGR or JPEG), newest frame only
// @output R<robot>.OBSTACLE (obstacle_t), one per accepted frame
// @endsystem
//
// A frame that is corrupted or unreadable publishes nothing (obstacle_t has
// no "rejected" flag, and valid = false would say "no obstacle near", the
// unsafe reading): the consumer keeps its last reading, and the frame is
// counted. Otherwise the reading of ObstacleDetector, with the frame's
// utime, robot and tick; the teammates seen in the frame are masked.
// Units: as obstacle_t (metres, radians).

#include <string>
#include <vector>

#include "omniform/agents/live_object.h"
#include "omniform/config/scenario_config.h"
#include "omniform/messages/messages.h"
#include "omniform/vision/color_blob_extractor.h"
#include "omniform/vision/corrupt_frame_detector.h"
#include "omniform/vision/frame_decoder.h"
#include "omniform/vision/obstacle_detector.h"
#include "omniform/vision/teammate_detector.h"

namespace omniform::vision {

class EdgeObstacleDetector final : public agents::LiveObject {
 public:
  /// Throws std::invalid_argument when `robot` is not in `scenario` (and
  /// whatever the cores throw).
  EdgeObstacleDetector(agents::Bus& bus, agents::Clock& clock, const config::ScenarioConfig& scenario, int robot,
                       const ObstacleDetectorParams& obstacle_params = {},
                       const TeammateDetectorParams& detector_params = {},
                       const CorruptFrameParams& corrupt_params = {});
  ~EdgeObstacleDetector() override;

  const FrameCounters& counters() const { return counters_; }

 private:
  void OnFrame(const omniform_msgs::frame_t& frame);

  std::string output_channel_;
  FrameDecoder decoder_;
  CorruptFrameDetector corrupt_;
  TeammateDetector teammates_;
  ObstacleDetector obstacles_;
  std::vector<Detection> detections_;
  std::vector<Eigen::Vector2d> teammate_points_;
  FrameCounters counters_;
};

}  // namespace omniform::vision
