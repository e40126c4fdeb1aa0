#pragma once
// A camera frame (omniform_msgs::frame_t, R<i>.IMAGE) as the packed YUYV
// image the vision cores read, whatever the link delivered: YUYV is viewed
// in place, BGR and JPEG (cv::imdecode) are converted into a buffer this
// object owns. A frame from outside may be anything, so every problem is a
// FrameStatus value, never an exception or a crash.
//
// BGR -> YUV: the inverse of OpenCV's COLOR_YUV2BGR_YUYV (ITU-R BT.601,
// limited range: Y 16..235, chroma 16..240 centred on 128), so that a YUYV
// frame sent as BGR (or JPEG) comes back with the same Y, U, V to within
// the rounding of the two conversions (and of the JPEG coding); the chroma
// of a YUYV pair is the mean of its two pixels', as a 4:2:2 encoder's is.

#include <cstdint>
#include <vector>

#include "omniform/messages/messages.h"
#include "omniform/vision/image_view.h"

namespace omniform::vision {

enum class FrameStatus {
  kOk,
  kEmpty,              ///< no bytes (e.g. a frame the link dropped)
  kWrongSize,          ///< width x height is not the camera's
  kBadBuffer,          ///< size does not match the format's byte count (or the data's length)
  kUnsupportedFormat,  ///< not one of frame_t's FORMAT_*
  kUndecodable,        ///< JPEG bytes cv::imdecode cannot read, or cut short (no end-of-image marker)
};

/// A short English name of `status`, e.g. "wrong size".
const char* ToString(FrameStatus status);

class FrameDecoder {
 public:
  /// Frames must be width x height [px] (the camera's). Throws
  /// std::invalid_argument when width is not even and positive or height
  /// is not positive.
  FrameDecoder(int width, int height);

  /// Points `*yuyv` at the frame's pixels as YUYV (into `frame` itself for a
  /// YUYV frame, so `frame` must outlive the view; into this decoder's buffer
  /// otherwise, valid until the next Decode). On a status other than kOk
  /// `*yuyv` is an empty view.
  FrameStatus Decode(const omniform_msgs::frame_t& frame, ImageView* yuyv);

  /// Hands the image the last Decode converted (a BGR or JPEG frame) to
  /// `*other` by swapping buffers: the view Decode gave then points into
  /// `*other` (a vector's swap keeps its elements where they are), and the
  /// next conversion reuses what `*other` held. False, and nothing changes,
  /// when the last frame was YUYV (viewed in place) or not decoded.
  bool ExchangeBuffer(std::vector<std::uint8_t>* other);

  int Width() const { return width_; }
  int Height() const { return height_; }

  /// Packs a BGR image (3 bytes per pixel, rows of 3 * width bytes) into
  /// YUYV (2 * width * height bytes at `yuyv`). Precondition: width even.
  static void BgrToYuyv(const std::uint8_t* bgr, int width, int height, std::uint8_t* yuyv);

 private:
  int width_;
  int height_;
  std::vector<std::uint8_t> buffer_;  // converted frames
  bool converted_ = false;            // the last Decode left its image in buffer_
};

}  // namespace omniform::vision
