#pragma once
// ColorBlobExtractor: the colour-segmentation logical sensor of §V as a live
// object — a thin agent over FrameDecoder, CorruptFrameDetector and
// TeammateDetector (issue 5 item 6).
//
// @system ColorBlobExtractor
// @input  R<robot>.IMAGE (frame_t: YUYV, BGR or JPEG), newest frame only
// @output R<robot>.DETECTIONS (detections_t), one per frame received
// @endsystem
//
// Every frame received gives one detections_t with the frame's utime, robot
// and tick. A frame the link corrupted (CorruptFrameDetector) or that cannot
// be read (empty, wrong size, bad buffer, unknown format, undecodable JPEG)
// gives frame_rejected = true and no detection, and is counted. Teammates
// are every other robot of the scenario, identified by their collar colour
// in the scenario's palette. The subscription keeps one frame waiting
// (SubscribeOptions{1}), so a slow extractor always works on the newest.
// Units: as detection_t (metres, radians, pixels).

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "omniform/agents/live_object.h"
#include "omniform/config/scenario_config.h"
#include "omniform/messages/messages.h"
#include "omniform/vision/corrupt_frame_detector.h"
#include "omniform/vision/frame_decoder.h"
#include "omniform/vision/teammate_detector.h"

namespace omniform::vision {

/// The teammates robot `robot` can see in `scenario`: every other robot,
/// with its collar colour and geometry.
std::vector<Teammate> TeammatesOf(const config::ScenarioConfig& scenario, int robot);

/// What a perception agent counted so far (thread-safe reads).
struct FrameCounters {
  std::atomic<std::uint64_t> frames{0};     ///< frames received
  std::atomic<std::uint64_t> corrupt{0};    ///< rejected as corrupted by the link
  std::atomic<std::uint64_t> malformed{0};  ///< rejected as unreadable
  std::uint64_t rejected() const { return corrupt.load() + malformed.load(); }
};

/// What both perception agents do first with a frame: decode it and check it
/// for link corruption, counting it and what is rejected. True when `view`
/// holds a usable image.
bool AcceptFrame(FrameDecoder& decoder, const CorruptFrameDetector& corrupt, const omniform_msgs::frame_t& frame,
                 FrameCounters& counters, ImageView* view);

class ColorBlobExtractor final : public agents::LiveObject {
 public:
  /// Throws std::invalid_argument when `robot` is not in `scenario` (and
  /// whatever the cores throw for its camera and palette).
  ColorBlobExtractor(agents::Bus& bus, agents::Clock& clock, const config::ScenarioConfig& scenario, int robot,
                     const TeammateDetectorParams& detector_params = {},
                     const CorruptFrameParams& corrupt_params = {});
  ~ColorBlobExtractor() override;

  const FrameCounters& counters() const { return counters_; }

 private:
  void OnFrame(const omniform_msgs::frame_t& frame);

  std::string output_channel_;
  FrameDecoder decoder_;
  CorruptFrameDetector corrupt_;
  TeammateDetector detector_;
  std::vector<Detection> detections_;
  FrameCounters counters_;
};

}  // namespace omniform::vision
