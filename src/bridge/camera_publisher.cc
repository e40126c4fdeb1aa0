#include "omniform/bridge/camera_publisher.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "omniform/vision/frame_decoder.h"

namespace omniform::bridge {
namespace {

constexpr double kDefaultFilePeriod = 0.05;  // 20 Hz, the paper's ΔT, for a file without an FPS
constexpr int64_t kDeviceRetryUs = 500000;

bool IsIndex(const std::string& source) {
  return !source.empty() && std::all_of(source.begin(), source.end(), [](unsigned char c) { return std::isdigit(c); });
}

std::string Size(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }

}  // namespace

CameraPublisher::CameraPublisher(agents::Bus& bus, agents::Clock& wall_clock, const CameraPublisherParams& params,
                                 std::function<void()> on_end, Reporter report)
    : LiveObject("camera_R" + std::to_string(params.robot), bus, wall_clock),
      params_(params),
      on_end_(std::move(on_end)),
      report_(ReporterOrStderr(std::move(report))),
      channel_(messages::RobotChannel(params.robot, messages::kImage)) {
  if (params.width <= 0 || params.height <= 0 || params.width % 2 != 0) {
    throw std::invalid_argument("camera of robot " + std::to_string(params.robot) + ": " +
                                Size(params.width, params.height) + " is not an even, positive size");
  }
  // The config refuses it already (bridge.video.jpeg_quality); params built
  // in code get the same range, not libjpeg's silent clamp.
  if (params.video.jpeg_quality < 1 || params.video.jpeg_quality > 100) {
    throw std::invalid_argument("camera of robot " + std::to_string(params.robot) + ": jpeg_quality " +
                                std::to_string(params.video.jpeg_quality) + " is not in [1, 100]");
  }
  const std::string& source = params.video.source;
  std::error_code ignored;
  is_file_ = !IsIndex(source) && std::filesystem::is_regular_file(source, ignored);
  // A path that is not there is said as such, without letting every
  // cv::VideoCapture backend probe it (some take seconds; one leaks).
  const bool path_like = !IsIndex(source) && source.find("://") == std::string::npos &&
                         source.find('!') == std::string::npos;  // not a URL or a GStreamer pipeline
  if (path_like && !std::filesystem::exists(source, ignored)) {
    throw std::invalid_argument("video source '" + source + "': no such file or device");
  }
  if (!OpenSource()) {
    throw std::invalid_argument("video source '" + params.video.source + "': cv::VideoCapture cannot open it" +
                                (is_file_ ? " (not a video file OpenCV can read)" : " (no such camera?)"));
  }
  if (is_file_) {
    const double fps = capture_.get(cv::CAP_PROP_FPS);
    frame_period_ = params.video.frame_rate > 0 ? 1.0 / params.video.frame_rate
                    : (std::isfinite(fps) && fps > 0 && fps <= 1000) ? 1.0 / fps
                                                                     : kDefaultFilePeriod;
    AddTimer(std::llround(frame_period_ * 1e6), [this] { ReadFile(); });
  }
}

CameraPublisher::~CameraPublisher() { Stop(); }

CameraPublisherStats CameraPublisher::stats() const {
  std::lock_guard lock(stats_mutex_);
  return stats_;
}

bool CameraPublisher::OpenSource() {
  const std::string& source = params_.video.source;
  bool opened = false;
  if (is_file_) {
    // Only the backends that read files: CAP_ANY would also let camera SDK
    // backends probe a file they cannot read (seconds, and a leak in libusb).
    for (const int api : {cv::CAP_FFMPEG, cv::CAP_GSTREAMER, cv::CAP_OPENCV_MJPEG}) {
      if ((opened = capture_.open(source, api))) break;
    }
  } else if (IsIndex(source)) {
    opened = capture_.open(std::stoi(source), cv::CAP_V4L2) || capture_.open(std::stoi(source));
  } else {
    opened = capture_.open(source);
  }
  if (opened && !is_file_ && params_.video.frame_rate > 0) capture_.set(cv::CAP_PROP_FPS, params_.video.frame_rate);
  return opened && capture_.isOpened();
}

void CameraPublisher::OnStart() {
  if (!is_file_) Post([this] { ReadDevice(); });
}

void CameraPublisher::ReadDevice() {
  if (stop_requested()) return;
  // Blocks until the device's next frame: it sets the pace.
  if (capture_.read(bgr_) && !bgr_.empty()) {
    {
      std::lock_guard lock(stats_mutex_);
      ++stats_.frames_read;
    }
    PublishFrame(bgr_);
    Post([this] { ReadDevice(); });
    return;
  }
  {
    std::lock_guard lock(stats_mutex_);
    ++stats_.read_failures;
  }
  if (!device_failing_) {
    device_failing_ = true;
    report_("video source '" + params_.video.source + "' delivers no frames; reopening it every " +
            std::to_string(kDeviceRetryUs / 1000) + " ms");
  }
  // Retry on a timer, not in a loop, so that Stop() is never kept waiting.
  auto retry = std::make_shared<TimerId>(0);
  *retry = AddTimer(kDeviceRetryUs, [this, retry] {
    capture_.release();
    if (!OpenSource()) return;
    CancelTimer(*retry);
    device_failing_ = false;
    report_("video source '" + params_.video.source + "' reopened");
    Post([this] { ReadDevice(); });
  });
}

void CameraPublisher::ReadFile() {
  bool ok = capture_.read(bgr_) && !bgr_.empty();
  if (!ok && params_.video.loop) {
    capture_.release();
    ok = OpenSource() && capture_.read(bgr_) && !bgr_.empty();
    std::lock_guard lock(stats_mutex_);
    ++stats_.loops;
  }
  if (!ok) {
    bool first = false;
    {
      std::lock_guard lock(stats_mutex_);
      first = !stats_.end_of_stream;
      stats_.end_of_stream = true;
    }
    if (first) {
      report_("video file '" + params_.video.source + "' ended after " + std::to_string(stats().frames_read) +
              " frames");
      if (on_end_) on_end_();
    }
    return;
  }
  {
    std::lock_guard lock(stats_mutex_);
    ++stats_.frames_read;
  }
  PublishFrame(bgr_);
}

bool CameraPublisher::PublishFrame(const cv::Mat& image) {
  const int width = params_.width;
  const int height = params_.height;
  {
    std::lock_guard lock(stats_mutex_);
    stats_.source_width = image.cols;
    stats_.source_height = image.rows;
  }
  cv::Mat bgr = image;
  if (bgr.type() == CV_8UC1) {
    cv::cvtColor(bgr, resized_, cv::COLOR_GRAY2BGR);
    bgr = resized_;
  } else if (bgr.type() == CV_8UC4) {
    cv::cvtColor(bgr, resized_, cv::COLOR_BGRA2BGR);
    bgr = resized_;
  } else if (bgr.type() != CV_8UC3) {
    std::lock_guard lock(stats_mutex_);
    ++stats_.refused;
    return false;
  }
  if (bgr.cols != width || bgr.rows != height) {
    const bool resize = params_.video.size_mismatch == config::FrameSizePolicy::kResize;
    if (!reported_size_) {
      reported_size_ = true;
      report_("video source '" + params_.video.source + "' gives " + Size(bgr.cols, bgr.rows) +
              " frames, robot " + std::to_string(params_.robot) + "'s camera is configured " + Size(width, height) +
              (resize ? ": resizing them (bridge.video.size_mismatch: resize)"
                      : ": refusing them (set camera.width_px/height_px, or bridge.video.size_mismatch: resize)"));
    }
    std::lock_guard lock(stats_mutex_);
    if (!resize) {
      ++stats_.refused;
      return false;
    }
    ++stats_.resized;
  }
  if (bgr.cols != width || bgr.rows != height) {
    cv::Mat scaled;
    cv::resize(bgr, scaled, cv::Size(width, height), 0, 0, cv::INTER_AREA);
    resized_ = scaled;
    bgr = resized_;
  }
  if (!bgr.isContinuous()) bgr = bgr.clone();

  frame_.utime = NowMicros();
  frame_.robot = params_.robot;
  frame_.tick = tick_++;
  frame_.camera_id = 0;
  frame_.width = width;
  frame_.height = height;
  if (params_.jpeg) {
    std::vector<uint8_t> jpeg;
    cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, params_.video.jpeg_quality});
    frame_.data = std::move(jpeg);
    frame_.format = omniform_msgs::frame_t::FORMAT_JPEG;
  } else {
    frame_.data.resize(static_cast<size_t>(width) * static_cast<size_t>(height) * 2);
    vision::FrameDecoder::BgrToYuyv(bgr.data, width, height, frame_.data.data());
    frame_.format = omniform_msgs::frame_t::FORMAT_YUYV;
  }
  frame_.size = static_cast<int32_t>(frame_.data.size());
  Publish(channel_, frame_);
  std::lock_guard lock(stats_mutex_);
  ++stats_.published;
  return true;
}

}  // namespace omniform::bridge
