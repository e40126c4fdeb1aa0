#include "omniform/vision/frame_decoder.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace omniform::vision {
namespace {

std::uint8_t ClampToByte(int value) { return static_cast<std::uint8_t>(std::clamp(value, 0, 255)); }

// BT.601 limited range in fixed point (coefficients × 2^16), the inverse of
// OpenCV's YUV -> BGR for the 4:2:2 codes.
constexpr int kShift = 16;
constexpr int kHalf = 1 << (kShift - 1);
inline int Luma(int r, int g, int b) { return (16829 * r + 33039 * g + 6416 * b + kHalf) >> kShift; }
inline int BlueDifference(int r, int g, int b) { return -9714 * r - 19070 * g + 28784 * b; }
inline int RedDifference(int r, int g, int b) { return 28784 * r - 24103 * g - 4681 * b; }

}  // namespace

const char* ToString(FrameStatus status) {
  switch (status) {
    case FrameStatus::kOk: return "ok";
    case FrameStatus::kEmpty: return "empty frame";
    case FrameStatus::kWrongSize: return "wrong size";
    case FrameStatus::kBadBuffer: return "size does not match the format";
    case FrameStatus::kUnsupportedFormat: return "unsupported format";
    case FrameStatus::kUndecodable: return "undecodable JPEG";
  }
  return "?";
}

FrameDecoder::FrameDecoder(int width, int height) : width_(width), height_(height) {
  if (width <= 0 || width % 2 != 0 || width > kMaxImageSide) {
    throw std::invalid_argument("FrameDecoder: width must be even and in [2, " + std::to_string(kMaxImageSide) +
                                "], got " + std::to_string(width));
  }
  if (height <= 0 || height > kMaxImageSide) {
    throw std::invalid_argument("FrameDecoder: height must be in [1, " + std::to_string(kMaxImageSide) + "], got " +
                                std::to_string(height));
  }
}

void FrameDecoder::BgrToYuyv(const std::uint8_t* bgr, int width, int height, std::uint8_t* yuyv) {
  for (int row = 0; row < height; ++row) {
    const std::uint8_t* in = bgr + static_cast<std::size_t>(row) * static_cast<std::size_t>(width) * 3;
    std::uint8_t* out = yuyv + static_cast<std::size_t>(row) * static_cast<std::size_t>(width) * 2;
    for (int x = 0; x + 1 < width; x += 2, in += 6, out += 4) {
      const int b0 = in[0], g0 = in[1], r0 = in[2], b1 = in[3], g1 = in[4], r1 = in[5];
      out[0] = ClampToByte(16 + Luma(r0, g0, b0));
      out[2] = ClampToByte(16 + Luma(r1, g1, b1));
      // The pair's chroma: the mean of both pixels' (sum, then one rounding).
      const int u = BlueDifference(r0, g0, b0) + BlueDifference(r1, g1, b1);
      const int v = RedDifference(r0, g0, b0) + RedDifference(r1, g1, b1);
      out[1] = ClampToByte(128 + ((u + (1 << kShift)) >> (kShift + 1)));
      out[3] = ClampToByte(128 + ((v + (1 << kShift)) >> (kShift + 1)));
    }
  }
}

FrameStatus FrameDecoder::Decode(const omniform_msgs::frame_t& frame, ImageView* yuyv) {
  *yuyv = ImageView{};
  converted_ = false;
  if (frame.size <= 0 || frame.data.empty()) return FrameStatus::kEmpty;
  if (static_cast<std::size_t>(frame.size) != frame.data.size()) return FrameStatus::kBadBuffer;
  const std::size_t pixels = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
  switch (frame.format) {
    case omniform_msgs::frame_t::FORMAT_YUYV:
      if (frame.width != width_ || frame.height != height_) return FrameStatus::kWrongSize;
      if (frame.data.size() != 2 * pixels) return FrameStatus::kBadBuffer;
      *yuyv = ImageView{frame.data.data(), frame.data.size(), width_, height_, PixelFormat::kYuyv};
      return FrameStatus::kOk;
    case omniform_msgs::frame_t::FORMAT_BGR:
      if (frame.width != width_ || frame.height != height_) return FrameStatus::kWrongSize;
      if (frame.data.size() != 3 * pixels) return FrameStatus::kBadBuffer;
      buffer_.resize(2 * pixels);
      BgrToYuyv(frame.data.data(), width_, height_, buffer_.data());
      break;
    case omniform_msgs::frame_t::FORMAT_JPEG: {
      // A JPEG whose tail the link lost decodes without an error: libjpeg
      // fills the missing blocks and only warns. Its end-of-image marker
      // (FF D9, which entropy-coded data cannot hold: an FF there is
      // followed by 00 or a restart marker) must close the bytes, trailing
      // zero padding aside (some MJPEG cameras pad their frames).
      std::size_t end = frame.data.size();
      while (end > 0 && frame.data[end - 1] == 0) --end;
      if (end < 2 || frame.data[end - 2] != 0xFF || frame.data[end - 1] != 0xD9) return FrameStatus::kUndecodable;
      cv::Mat bgr;
      try {
        const cv::Mat bytes(1, static_cast<int>(frame.data.size()), CV_8UC1, const_cast<std::uint8_t*>(frame.data.data()));
        bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
      } catch (const cv::Exception&) {
        return FrameStatus::kUndecodable;
      }
      if (bgr.empty() || bgr.type() != CV_8UC3) return FrameStatus::kUndecodable;
      // The header's size, not the message's width/height, is what the pixels are.
      if (bgr.cols != width_ || bgr.rows != height_) return FrameStatus::kWrongSize;
      if (!bgr.isContinuous()) bgr = bgr.clone();
      buffer_.resize(2 * pixels);
      BgrToYuyv(bgr.ptr<std::uint8_t>(0), width_, height_, buffer_.data());
      break;
    }
    default: return FrameStatus::kUnsupportedFormat;
  }
  *yuyv = ImageView{buffer_.data(), buffer_.size(), width_, height_, PixelFormat::kYuyv};
  converted_ = true;
  return FrameStatus::kOk;
}

bool FrameDecoder::ExchangeBuffer(std::vector<std::uint8_t>* other) {
  if (!converted_) return false;
  buffer_.swap(*other);
  converted_ = false;
  return true;
}

}  // namespace omniform::vision
