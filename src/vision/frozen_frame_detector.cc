#include "omniform/vision/frozen_frame_detector.h"

#include <cstring>

namespace omniform::vision {

std::uint64_t FrozenFrameDetector::PixelHash(const std::uint8_t* data, std::size_t size) {
  // Eight bytes a step, each word mixed in by a multiply and a rotation (the
  // core of the xxHash/Murmur family), on four independent lanes so that the
  // multiplies overlap (one lane's chain of dependent multiplies is what
  // bounds the speed): a 614 KB frame in a few tens of µs — this runs on every
  // frame — and every byte still reaches every bit of the result.
  constexpr std::uint64_t kPrime1 = 0x9E3779B185EBCA87ULL, kPrime2 = 0xC2B2AE3D27D4EB4FULL;
  const auto mix = [](std::uint64_t lane, std::uint64_t word) {
    lane ^= word * kPrime2;
    return ((lane << 31) | (lane >> 33)) * kPrime1;
  };
  std::uint64_t lanes[4] = {0x27D4EB2F165667C5ULL ^ (size * kPrime1), kPrime1, kPrime2, 0x165667B19E3779F9ULL};
  std::size_t i = 0;
  for (; i + 32 <= size; i += 32) {
    for (int k = 0; k < 4; ++k) {
      std::uint64_t word;
      std::memcpy(&word, data + i + 8 * k, sizeof word);
      lanes[k] = mix(lanes[k], word);
    }
  }
  std::uint64_t hash = lanes[0];
  for (int k = 1; k < 4; ++k) hash = mix(hash, lanes[k]);
  for (; i + 8 <= size; i += 8) {
    std::uint64_t word;
    std::memcpy(&word, data + i, sizeof word);
    hash = mix(hash, word);
  }
  for (; i < size; ++i) hash = (hash ^ data[i]) * kPrime1;
  hash ^= hash >> 33;
  hash *= kPrime2;
  hash ^= hash >> 29;
  return hash;
}

FrozenCheck FrozenFrameDetector::Check(const ImageView& image) {
  FrozenCheck check;
  if (image.data == nullptr || image.size == 0) return check;
  const std::uint64_t hash = PixelHash(image.data, image.size);
  check.repeated = has_previous_ && hash == previous_hash_ && image.size == previous_size_;
  has_previous_ = true;
  previous_hash_ = hash;
  previous_size_ = image.size;
  return check;
}

}  // namespace omniform::vision
