#include "omniform/vision/yuv_lut_segmenter.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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

// The chroma box round grey that no colour meets: from (128, 128), each
// side moved out by one while the row or column it adds has no class.
std::optional<YuvLutSegmenter::ChromaBox> GrowBackgroundBox(const std::array<std::uint8_t, 256>& u_table,
                                                             const std::array<std::uint8_t, 256>& v_table) {
  const auto clear = [&](int u_min, int u_max, int v_min, int v_max) {
    for (int u = u_min; u <= u_max; ++u) {
      for (int v = v_min; v <= v_max; ++v) {
        if ((u_table[static_cast<std::size_t>(u)] & v_table[static_cast<std::size_t>(v)]) != 0) return false;
      }
    }
    return true;
  };
  int u_min = 128, u_max = 128, v_min = 128, v_max = 128;
  if (!clear(u_min, u_max, v_min, v_max)) return std::nullopt;
  for (bool grown = true; grown;) {
    const int before = (u_max - u_min) + (v_max - v_min);
    if (u_min > 0 && clear(u_min - 1, u_min - 1, v_min, v_max)) --u_min;
    if (u_max < 255 && clear(u_max + 1, u_max + 1, v_min, v_max)) ++u_max;
    if (v_min > 0 && clear(u_min, u_max, v_min - 1, v_min - 1)) --v_min;
    if (v_max < 255 && clear(u_min, u_max, v_max + 1, v_max + 1)) ++v_max;
    grown = (u_max - u_min) + (v_max - v_min) > before;
  }
  return YuvLutSegmenter::ChromaBox{static_cast<std::uint8_t>(u_min), static_cast<std::uint8_t>(u_max),
                                    static_cast<std::uint8_t>(v_min), static_cast<std::uint8_t>(v_max)};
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
  background_ = GrowBackgroundBox(u_table_, v_table_);
}

int YuvLutSegmenter::ColorIndex(const std::string& name) const {
  for (std::size_t c = 0; c < names_.size(); ++c) {
    if (names_[c] == name) return static_cast<int>(c);
  }
  return -1;
}

bool YuvLutSegmenter::ClassifyRow(const std::uint8_t* yuyv, int width, std::uint8_t* classes) const {
  const std::uint8_t* y_table = y_table_.data();
  const std::uint8_t* u_table = u_table_.data();
  const std::uint8_t* v_table = v_table_.data();
  std::uint32_t seen = 0;  // OR of every class written
  // Eight pixels (4 pairs, 16 bytes) by the tables. Most of a frame is
  // floor: the pair's chroma rules every colour out, so the Y look-ups are
  // skipped.
  const auto eight = [&](int x) {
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
      return;
    }
    const std::uint8_t* pixel = yuyv + 2 * x;
    for (int pair = 0; pair < 4; ++pair) {
      classes[x + 2 * pair] = static_cast<std::uint8_t>(chroma[pair] & y_table[pixel[4 * pair]]);
      classes[x + 2 * pair + 1] = static_cast<std::uint8_t>(chroma[pair] & y_table[pixel[4 * pair + 2]]);
      seen |= classes[x + 2 * pair] | classes[x + 2 * pair + 1];
    }
  };
  int x = 0;
#if defined(__SSE2__)
  // Sixteen pixels (32 bytes) at a time whose pairs' chroma all lie in the
  // background box are class 0 without a look-up.
  if (background_) {
    const auto byte = [](int value) { return static_cast<char>(static_cast<std::uint8_t>(value)); };
    const char u_min = byte(background_->u_min), u_max = byte(background_->u_max);
    const char v_min = byte(background_->v_min), v_max = byte(background_->v_max);
    const char y_min = byte(0), y_max = byte(255);
    // Bounds per byte of Y0 U Y1 V: Y unbounded.
    const __m128i low = _mm_setr_epi8(y_min, u_min, y_min, v_min, y_min, u_min, y_min, v_min, y_min, u_min, y_min,
                                      v_min, y_min, u_min, y_min, v_min);
    const __m128i high = _mm_setr_epi8(y_max, u_max, y_max, v_max, y_max, u_max, y_max, v_max, y_max, u_max, y_max,
                                       v_max, y_max, u_max, y_max, v_max);
    for (; x + 16 <= width; x += 16) {
      const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(yuyv + 2 * x));
      const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(yuyv + 2 * x + 16));
      const __m128i outside = _mm_or_si128(_mm_or_si128(_mm_subs_epu8(a, high), _mm_subs_epu8(low, a)),
                                           _mm_or_si128(_mm_subs_epu8(b, high), _mm_subs_epu8(low, b)));
      if (_mm_movemask_epi8(_mm_cmpeq_epi8(outside, _mm_setzero_si128())) == 0xFFFF) {
        std::memset(classes + x, 0, 16);
      } else {
        eight(x);
        eight(x + 8);
      }
    }
  }
#endif
  for (; x + 8 <= width; x += 8) eight(x);
  for (; x + 2 <= width; x += 2) {
    const std::uint8_t* pair = yuyv + 2 * x;
    const auto chroma = static_cast<std::uint8_t>(u_table[pair[1]] & v_table[pair[3]]);
    classes[x] = static_cast<std::uint8_t>(chroma & y_table[pair[0]]);
    classes[x + 1] = static_cast<std::uint8_t>(chroma & y_table[pair[2]]);
    seen |= classes[x] | classes[x + 1];
  }
  return seen != 0;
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
