#include "omniform/vision/yuv_lut_segmenter.h"

#include <cstring>
#include <stdexcept>

// ClassifyRow reads a pair's U and V out of a little-endian 64-bit word.
#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "YuvLutSegmenter::ClassifyRow assumes a little-endian machine"
#endif

namespace omniform::vision {
namespace {

void CheckInterval(const config::ColorConfig& color, const char* channel, const std::array<int, 2>& interval) {
  if (interval[0] < 0 || interval[1] > 255 || interval[0] > interval[1]) {
    throw std::invalid_argument("colour '" + color.name + "': " + channel + " interval [" +
                                std::to_string(interval[0]) + ", " + std::to_string(interval[1]) +
                                "] must lie in [0, 255] with min <= max");
  }
}

void Mark(std::array<std::uint8_t, 256>& table, const std::array<int, 2>& interval, std::uint8_t bit) {
  for (int value = interval[0]; value <= interval[1]; ++value) table[static_cast<std::size_t>(value)] |= bit;
}

}  // namespace

YuvLutSegmenter::YuvLutSegmenter(const std::vector<config::ColorConfig>& colors) {
  if (colors.size() > static_cast<std::size_t>(config::kMaxColors)) {
    throw std::invalid_argument("YuvLutSegmenter: " + std::to_string(colors.size()) + " colours given, at most " +
                                std::to_string(config::kMaxColors) + " are supported");
  }
  for (std::size_t c = 0; c < colors.size(); ++c) {
    const config::ColorConfig& color = colors[c];
    CheckInterval(color, "y", color.y);
    CheckInterval(color, "u", color.u);
    CheckInterval(color, "v", color.v);
    const auto bit = static_cast<std::uint8_t>(1u << c);
    Mark(y_table_, color.y, bit);
    Mark(u_table_, color.u, bit);
    Mark(v_table_, color.v, bit);
    names_.push_back(color.name);
  }
}

int YuvLutSegmenter::ColorIndex(const std::string& name) const {
  for (std::size_t c = 0; c < names_.size(); ++c) {
    if (names_[c] == name) return static_cast<int>(c);
  }
  return -1;
}

void YuvLutSegmenter::ClassifyRow(const std::uint8_t* yuyv, int width, std::uint8_t* classes) const {
  const std::uint8_t* y_table = y_table_.data();
  const std::uint8_t* u_table = u_table_.data();
  const std::uint8_t* v_table = v_table_.data();
  int x = 0;
  // Four pairs (8 pixels, 16 bytes) at a time. Most of a frame is floor: the
  // pair's chroma rules every colour out, so the Y look-ups are skipped.
  for (; x + 8 <= width; x += 8) {
    std::uint64_t word[2];
    std::memcpy(word, yuyv + 2 * x, sizeof(word));
    std::uint8_t chroma[4];
    for (int half = 0; half < 2; ++half) {
      const std::uint64_t w = word[half];
      chroma[2 * half] = static_cast<std::uint8_t>(u_table[(w >> 8) & 0xFF] & v_table[(w >> 24) & 0xFF]);
      chroma[2 * half + 1] = static_cast<std::uint8_t>(u_table[(w >> 40) & 0xFF] & v_table[w >> 56]);
    }
    std::uint32_t any;
    std::memcpy(&any, chroma, sizeof(any));
    if (any == 0) {
      std::memset(classes + x, 0, 8);
      continue;
    }
    const std::uint8_t* pixel = yuyv + 2 * x;
    for (int pair = 0; pair < 4; ++pair) {
      classes[x + 2 * pair] = static_cast<std::uint8_t>(chroma[pair] & y_table[pixel[4 * pair]]);
      classes[x + 2 * pair + 1] = static_cast<std::uint8_t>(chroma[pair] & y_table[pixel[4 * pair + 2]]);
    }
  }
  for (; x + 2 <= width; x += 2) {
    const std::uint8_t* pair = yuyv + 2 * x;
    const auto chroma = static_cast<std::uint8_t>(u_table[pair[1]] & v_table[pair[3]]);
    classes[x] = static_cast<std::uint8_t>(chroma & y_table[pair[0]]);
    classes[x + 1] = static_cast<std::uint8_t>(chroma & y_table[pair[2]]);
  }
}

ImageStatus YuvLutSegmenter::Classify(const ImageView& image, std::vector<std::uint8_t>* classes) const {
  const ImageStatus status = CheckYuyv(image);
  if (status != ImageStatus::kOk) {
    classes->clear();
    return status;
  }
  const auto width = static_cast<std::size_t>(image.width);
  classes->resize(width * static_cast<std::size_t>(image.height));
  for (int row = 0; row < image.height; ++row) {
    const std::size_t offset = static_cast<std::size_t>(row) * width;
    ClassifyRow(image.data + 2 * offset, image.width, classes->data() + offset);
  }
  return ImageStatus::kOk;
}

}  // namespace omniform::vision
