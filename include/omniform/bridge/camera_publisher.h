#pragma once
// CameraPublisher: the camera side of formation_bridge — frames from
// cv::VideoCapture (a V4L2 device path such as /dev/video0, a device index
// such as "0", or a video file) published on R<robot>.IMAGE as frame_t,
// exactly as formation_sim publishes its rendered frames, so that
// formation_node cannot tell the two apart.
//
// @system CameraPublisher
// @output R<robot>.IMAGE (frame_t): YUYV (FORMAT_YUYV) raw, or JPEG
//         (FORMAT_JPEG) when `jpeg` (formation_bridge sets it for udpm://)
// @endsystem
//
// Each frame: utime = the wall clock at capture (µs), robot, camera_id 0,
// tick = a frame counter from 0. (frame_t.lcm says −1 for hardware, but the
// node's controllers answer a frame only if its tick is above the last one
// they answered — a constant −1 would be answered never — and a counter is
// also what a log's reader wants.) A frame that is not the robot's configured
// camera size is refused (dropped, counted, said once) or, with
// size_mismatch: resize, scaled to it (cv::INTER_AREA; right only if the
// calibration was made at the configured size).
// Pacing: a device is read as fast as it delivers (its own rate; frame_rate
// > 0 asks it for that rate); a file is read at frame_rate, else its own FPS,
// else 20 Hz. At the end of a file: back to its start with `loop`, else
// `on_end` is called once (formation_bridge then exits 0). A device that
// stops delivering is reported once, counted and reopened every 0.5 s.

#include <cstdint>
#include <functional>
#include <mutex>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "omniform/agents/live_object.h"
#include "omniform/bridge/reporter.h"
#include "omniform/config/bridge_config.h"
#include "omniform/messages/messages.h"

namespace omniform::bridge {

struct CameraPublisherParams {
  int robot = 1;
  config::VideoSourceConfig video;
  int width = 640;    ///< [px] the robot's configured camera (config::CameraParams)
  int height = 480;   ///< [px]
  bool jpeg = false;  ///< publish JPEG-encoded (udpm://) instead of raw YUYV
};

struct CameraPublisherStats {
  uint64_t frames_read = 0;
  uint64_t published = 0;
  uint64_t resized = 0;
  uint64_t refused = 0;        ///< wrong size, size_mismatch: refuse
  uint64_t read_failures = 0;  ///< a device that delivered nothing
  uint64_t loops = 0;          ///< times a file started over
  bool end_of_stream = false;
  int source_width = 0;        ///< of the last frame read
  int source_height = 0;
};

class CameraPublisher final : public agents::LiveObject {
 public:
  /// Opens the source; throws std::invalid_argument naming it when it does
  /// not exist or cannot be opened, or for an odd or non-positive width/height.
  CameraPublisher(agents::Bus& bus, agents::Clock& wall_clock, const CameraPublisherParams& params,
                  std::function<void()> on_end = {}, Reporter report = {});
  ~CameraPublisher() override;

  CameraPublisherStats stats() const;
  bool is_file() const { return is_file_; }
  /// [s] between frames read from a file (0 for a device: its own pace).
  double frame_period() const { return frame_period_; }

 private:
  void OnStart() override;
  void ReadDevice();
  void ReadFile();
  /// Converts and publishes one frame; false if refused.
  bool PublishFrame(const cv::Mat& bgr);
  bool OpenSource();

  CameraPublisherParams params_;
  std::function<void()> on_end_;
  Reporter report_;
  std::string channel_;
  cv::VideoCapture capture_;
  bool is_file_ = false;
  double frame_period_ = 0.0;
  int64_t tick_ = 0;
  bool reported_size_ = false;
  bool device_failing_ = false;
  cv::Mat bgr_;
  cv::Mat resized_;
  omniform_msgs::frame_t frame_{};

  mutable std::mutex stats_mutex_;
  CameraPublisherStats stats_;
};

}  // namespace omniform::bridge
