#include "omniform/vision/image_view.h"

namespace omniform::vision {

ImageStatus CheckYuyv(const ImageView& image) {
  if (image.data == nullptr || image.width <= 0 || image.height <= 0) return ImageStatus::kEmpty;
  if (image.format != PixelFormat::kYuyv) return ImageStatus::kWrongFormat;
  if (image.width > kMaxImageSide || image.height > kMaxImageSide) return ImageStatus::kTooLarge;
  if (image.width % 2 != 0) return ImageStatus::kOddWidth;
  const std::size_t needed = static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 2;
  if (image.size < needed) return ImageStatus::kBufferTooShort;
  return ImageStatus::kOk;
}

const char* ToString(ImageStatus status) {
  switch (status) {
    case ImageStatus::kOk: return "ok";
    case ImageStatus::kEmpty: return "empty image";
    case ImageStatus::kWrongFormat: return "not YUYV";
    case ImageStatus::kOddWidth: return "odd width";
    case ImageStatus::kTooLarge: return "image too large";
    case ImageStatus::kBufferTooShort: return "buffer too short";
  }
  return "?";
}

}  // namespace omniform::vision
