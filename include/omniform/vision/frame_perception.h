#pragma once
// What a robot's perception does first with every camera frame, once: decode
// it (FrameDecoder), check it for link corruption (CorruptFrameDetector) and
// for a frozen link (FrozenFrameDetector: the previous frame's pixels again) and
// find the teammates in it (TeammateDetector: segmentation, blobs, rays).
// The result is a PerceivedFrame, immutable once made, that the robot's two
// perception agents share in-process as a shared_ptr<const PerceivedFrame>:
// ColorBlobExtractor makes it and publishes the detections, and hands it to
// EdgeObstacleDetector, which masks the teammates it lists and walks the
// floor in its pixels — so a frame is decoded, checked and segmented once per
// robot, not once per agent (not the same work twice per frame).
//
// Pixels: a product that leaves the thread that made it must own its pixels
// (Pixels::kOwned: a YUYV frame's bytes are copied into a recycled buffer,
// a converted BGR or JPEG frame's buffer is handed over without a copy); one
// used only inside the frame's handler may borrow them (kBorrowed: they
// point into the frame or the decoder, valid until the next Perceive).
//
// Not thread-safe (one per agent); the products are, being immutable.
// Units: as Detection (metres, radians, pixels).

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "omniform/config/scenario_config.h"
#include "omniform/messages/messages.h"
#include "omniform/vision/corrupt_frame_detector.h"
#include "omniform/vision/frame_decoder.h"
#include "omniform/vision/frozen_frame_detector.h"
#include "omniform/vision/image_view.h"
#include "omniform/vision/teammate_detector.h"

namespace omniform::vision {

/// The teammates robot `robot` can see in `scenario`: every other robot,
/// with its collar colour (or two bands' colours) and geometry.
std::vector<Teammate> TeammatesOf(const config::ScenarioConfig& scenario, int robot);

/// What a perception agent counted so far (thread-safe reads).
struct FrameCounters {
  std::atomic<std::uint64_t> frames{0};     ///< frames received
  std::atomic<std::uint64_t> corrupt{0};    ///< rejected as corrupted by the link
  std::atomic<std::uint64_t> malformed{0};  ///< rejected as unreadable
  std::atomic<std::uint64_t> decoded{0};    ///< frames this agent decoded and checked itself
  std::atomic<std::uint64_t> segmented{0};  ///< frames this agent segmented itself (colours, blobs, rays)
  std::uint64_t rejected() const { return corrupt.load() + malformed.load(); }
};

enum class FrameVerdict {
  kAccepted,   ///< decoded, clean: `image` and `teammates` hold it
  kMalformed,  ///< unreadable (empty, wrong size, bad buffer, unknown format, undecodable JPEG)
  kCorrupt,    ///< the link corrupted it (CorruptFrameDetector) or froze (FrozenFrameDetector)
};

/// One frame as perceived once. Immutable after FramePerception::Perceive.
struct PerceivedFrame {
  std::int64_t utime = 0;  ///< [µs] the frame's
  std::int32_t robot = 0;
  std::int64_t tick = 0;
  FrameVerdict verdict = FrameVerdict::kMalformed;
  FrameStatus decode_status = FrameStatus::kEmpty;
  /// The decoded YUYV image (accepted frames only; empty otherwise).
  ImageView image;
  /// Owner of image's bytes for an owned product (null when borrowed).
  std::shared_ptr<const std::vector<std::uint8_t>> pixels;
  /// The teammates seen (accepted frames only), as TeammateDetector::Detect gives them.
  std::vector<Detection> teammates;

  bool accepted() const { return verdict == FrameVerdict::kAccepted; }
};

/// Counts a frame received and, if it was rejected, why (frames, malformed, corrupt).
void CountVerdict(const PerceivedFrame& perceived, FrameCounters& counters);

class FramePerception {
 public:
  enum class Pixels { kBorrowed, kOwned };

  /// Throws std::invalid_argument when `robot` is not in `scenario` (and
  /// whatever the cores throw for its camera and palette).
  FramePerception(const config::ScenarioConfig& scenario, int robot, const TeammateDetectorParams& detector_params = {},
                  const CorruptFrameParams& corrupt_params = {});
  ~FramePerception();
  FramePerception(const FramePerception&) = delete;
  FramePerception& operator=(const FramePerception&) = delete;

  /// Decodes and checks `frame` and finds its teammates; counts in
  /// `counters` the work done (decoded, segmented), not the verdict.
  std::shared_ptr<const PerceivedFrame> Perceive(const omniform_msgs::frame_t& frame, Pixels pixels,
                                                 FrameCounters& counters);

  const TeammateDetector& Teammates() const { return detector_; }

 private:
  class BufferPool;

  FrameDecoder decoder_;
  CorruptFrameDetector corrupt_;
  FrozenFrameDetector frozen_;
  TeammateDetector detector_;
  std::shared_ptr<BufferPool> pool_;
};

}  // namespace omniform::vision
