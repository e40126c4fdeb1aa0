// FrameToBgr (frame_image.h).
#include "omniform/report/frame_image.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdint>

namespace omniform::report {

cv::Mat FrameToBgr(const omniform_msgs::frame_t& frame) {
  using Frame = omniform_msgs::frame_t;
  // `size` is the frame's length: a frame decoded into a reused message with
  // size 0 keeps the previous one's bytes in `data` (lcm-gen leaves an
  // empty array alone).
  if (frame.size <= 0 || static_cast<size_t>(frame.size) != frame.data.size()) return {};
  try {
    if (frame.format == Frame::FORMAT_JPEG) {
      if (frame.data.empty()) return {};
      cv::Mat image = cv::imdecode(frame.data, cv::IMREAD_COLOR);
      return image.type() == CV_8UC3 ? image : cv::Mat();
    }
    const bool sane_size = frame.width >= 1 && frame.height >= 1 && frame.width <= kMaxFrameSide &&
                           frame.height <= kMaxFrameSide;
    if (!sane_size) return {};
    const auto pixels = static_cast<size_t>(frame.width) * static_cast<size_t>(frame.height);
    // cv::Mat over the message's bytes: read only (the Mat is not written).
    auto* bytes = const_cast<uint8_t*>(frame.data.data());
    if (frame.format == Frame::FORMAT_YUYV) {
      if (frame.width % 2 != 0 || frame.data.size() != 2 * pixels) return {};
      cv::Mat bgr;
      cv::cvtColor(cv::Mat(frame.height, frame.width, CV_8UC2, bytes), bgr, cv::COLOR_YUV2BGR_YUYV);
      return bgr;
    }
    if (frame.format == Frame::FORMAT_BGR) {
      if (frame.data.size() != 3 * pixels) return {};
      return cv::Mat(frame.height, frame.width, CV_8UC3, bytes).clone();
    }
  } catch (const cv::Exception&) {
    return {};
  }
  return {};
}

}  // namespace omniform::report
