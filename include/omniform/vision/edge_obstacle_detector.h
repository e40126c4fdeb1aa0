#pragma once
// EdgeObstacleDetector: the obstacle and collision detectors of §V as a live
// object — a thin agent over ObstacleDetector, with the teammates' trucks
// masked where their collars are seen (§V of the paper).
//
// @system EdgeObstacleDetector
// @input  FrameSource::kImage: R<robot>.IMAGE (frame_t: YUYV, BGR or JPEG),
//         newest frame only, perceived here (FramePerception);
//         FrameSource::kExtractor: the frames the robot's ColorBlobExtractor
//         perceived (OfferFrame, in-process), newest only
//         R<robot>.COMMAND (command_t): the robot's own commands, the
//         odometry of the obstacle memory
// @output R<robot>.OBSTACLE (obstacle_t), one per accepted frame
// @endsystem
//
// A frame that is corrupted or unreadable publishes nothing (obstacle_t has
// no "rejected" flag, and valid = false would say "no obstacle near", the
// unsafe reading): the consumer keeps its last reading, and the frame is
// counted. Otherwise the reading of ObstacleDetector, with the frame's
// utime, robot and tick; the teammates seen in the frame are masked, and
// bases hidden in the blind band round the own body are explained by where
// they were seen before, moved with the robot's own motion (ObstacleMemory:
// the truck's executed arcs from its commands between the two frames).
// The objects the config declares carried (`objects[].carried`, §VI-B.4)
// are masked by their grasp regions (CarriedObjectRegions: the config's
// start geometry, not the simulator's truth), unless the caller's
// ObstacleDetectorParams name regions of their own.
// With kExtractor the frame is decoded, checked and segmented once, by the
// extractor, and this agent only walks the floor (counters().decoded and
// .segmented stay 0); its readings are the same as with kImage when both
// agents have the same TeammateDetectorParams and CorruptFrameParams.
// Units: as obstacle_t (metres, radians).

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "omniform/agents/live_object.h"
#include "omniform/config/scenario_config.h"
#include "omniform/estimators/command_history.h"
#include "omniform/estimators/follower_motion_model.h"
#include "omniform/messages/messages.h"
#include "omniform/vision/frame_perception.h"
#include "omniform/vision/obstacle_detector.h"
#include "omniform/vision/obstacle_memory.h"
#include "omniform/vision/teammate_detector.h"

namespace omniform::vision {

/// Where an EdgeObstacleDetector gets its frames.
enum class FrameSource {
  kImage,      ///< subscribes to R<robot>.IMAGE and perceives each frame itself (runs alone)
  kExtractor,  ///< the robot's ColorBlobExtractor offers the frames it perceived (ShareFramesWith)
};

class EdgeObstacleDetector final : public agents::LiveObject {
 public:
  /// Throws std::invalid_argument when `robot` is not in `scenario` (and
  /// whatever the cores throw). `detector_params` and `corrupt_params` are
  /// used with FrameSource::kImage only (otherwise the extractor's apply).
  EdgeObstacleDetector(agents::Bus& bus, agents::Clock& clock, const config::ScenarioConfig& scenario, int robot,
                       const ObstacleDetectorParams& obstacle_params = {},
                       const TeammateDetectorParams& detector_params = {},
                       const CorruptFrameParams& corrupt_params = {}, FrameSource source = FrameSource::kImage);
  ~EdgeObstacleDetector() override;

  /// Hands over a frame the robot's extractor perceived; it is handled on
  /// this agent's thread. Thread-safe. One frame waits at most: a newer one
  /// replaces it (as the image subscription keeps only the newest).
  void OfferFrame(std::shared_ptr<const PerceivedFrame> frame);

  FrameSource Source() const { return source_; }
  int robot() const { return robot_; }
  const FrameCounters& counters() const { return counters_; }

 private:
  void OnFrame(const omniform_msgs::frame_t& frame);
  void OnCommand(const omniform_msgs::command_t& command);
  void TakeOffered();
  void Handle(const PerceivedFrame& frame);

  int robot_;
  FrameSource source_;
  std::string output_channel_;
  std::optional<FramePerception> perception_;  // kImage only
  ObstacleDetector obstacles_;
  ObstacleMemory memory_;
  estimators::CommandHistory commands_;
  estimators::FollowerMotionModel motion_;
  bool has_frame_time_ = false;
  int64_t last_frame_utime_ = 0;  // µs, the last frame read
  std::vector<Eigen::Vector2d> teammate_points_;
  FrameCounters counters_;
  std::mutex offered_mutex_;                        // guards offered_
  std::shared_ptr<const PerceivedFrame> offered_;   // waiting for this agent's thread
};

}  // namespace omniform::vision
