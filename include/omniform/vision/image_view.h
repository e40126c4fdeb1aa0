#pragma once
// A borrowed view of one camera frame's bytes, and the check that a frame is
// a well-formed packed YUYV image before any pixel of it is read.
//
// YUYV (YUY2) is packed 4:2:2: each pair of horizontally adjacent pixels
// takes four bytes Y0 U Y1 V; both pixels of a pair share the pair's U and V
// (see YuvLutSegmenter for how that chroma is used). Rows are contiguous,
// 2 * width bytes each, top row first.

#include <cstddef>
#include <cstdint>

namespace omniform::vision {

/// How a frame's bytes are laid out (mirrors frame_t::FORMAT_*).
enum class PixelFormat { kYuyv, kBgr, kJpeg, kOther };

/// A non-owning view of a frame: the caller keeps `data` alive while it is used.
struct ImageView {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;  ///< bytes available at data
  int width = 0;         ///< [px]
  int height = 0;        ///< [px]
  PixelFormat format = PixelFormat::kYuyv;
};

/// What is wrong with a frame, if anything. An expected run-time outcome
/// (a frame from outside may be anything), so a value, not an exception.
enum class ImageStatus {
  kOk,
  kEmpty,           ///< null data, or width or height not positive
  kWrongFormat,     ///< not YUYV
  kOddWidth,        ///< YUYV pairs need an even width
  kTooLarge,        ///< width or height above kMaxImageSide
  kBufferTooShort,  ///< size < width * height * 2
};

/// Largest width or height accepted [px]: keeps every pixel index in an int.
inline constexpr int kMaxImageSide = 16384;

/// kOk when `image` can be read as width x height YUYV pixels.
ImageStatus CheckYuyv(const ImageView& image);

/// A short English name of `status`, e.g. "buffer too short".
const char* ToString(ImageStatus status);

}  // namespace omniform::vision
