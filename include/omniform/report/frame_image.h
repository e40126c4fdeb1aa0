#pragma once
// One logged camera frame (R<i>.IMAGE, frame_t) as a BGR image, for the
// video's insets, decoded with OpenCV alone (the report does not depend on
// the vision library):
//   FORMAT_YUYV  packed 4:2:2, exactly width · height · 2 bytes, width even
//                (cv::COLOR_YUV2BGR_YUYV);
//   FORMAT_BGR   exactly width · height · 3 bytes;
//   FORMAT_JPEG  cv::imdecode of the bytes (whatever size the JPEG says).
// Anything else (a size that disagrees with width × height, a width or height
// outside [1, 8192], an unknown format, a JPEG that does not decode) gives an
// empty cv::Mat: a status, never an exception.
#include <opencv2/core.hpp>

#include "omniform/messages/messages.h"

namespace omniform::report {

/// [px] the largest width or height accepted for a raw frame.
inline constexpr int kMaxFrameSide = 8192;

/// The frame as CV_8UC3 BGR, or an empty Mat when it does not decode.
cv::Mat FrameToBgr(const omniform_msgs::frame_t& frame);

}  // namespace omniform::report
