#include "omniform/vision/frozen_frame_detector.h"

#include <cstring>

#include "omniform/target_clones.h"

namespace omniform::vision {

namespace {

constexpr std::uint64_t kPrime1 = 0x9E3779B185EBCA87ULL, kPrime2 = 0xC2B2AE3D27D4EB4FULL;

std::uint64_t Mix(std::uint64_t lane, std::uint64_t word) {
  lane ^= word * kPrime2;
  return ((lane << 31) | (lane >> 33)) * kPrime1;
}

// The bulk of a frame: 128 bytes a step on 32 independent 32-bit lanes
// (four vectors of eight, so that four multiply chains overlap), each word
// mixed in by xxHash32's round (multiply, rotate, multiply). Built for AVX2
// too, chosen at run time: the same integer arithmetic, so the same hash.
// Returns the bytes consumed (a multiple of 128).
typedef std::uint32_t Lanes8 __attribute__((vector_size(32)));
constexpr int kVectors = 4;
constexpr int kLanes = kVectors * 8;
OMNIFORM_TARGET_CLONES("avx2", "default")
std::size_t HashStripes(const std::uint8_t* data, std::size_t size, std::uint32_t* lanes) {
  constexpr std::uint32_t kRound1 = 0x9E3779B1u, kRound2 = 0x85EBCA77u;
  Lanes8 acc[kVectors];
  std::memcpy(acc, lanes, sizeof acc);
  std::size_t i = 0;
  for (; i + sizeof acc <= size; i += sizeof acc) {
    for (int k = 0; k < kVectors; ++k) {
      Lanes8 word;
      std::memcpy(&word, data + i + sizeof(Lanes8) * static_cast<std::size_t>(k), sizeof word);
      const Lanes8 lane = acc[k] + word * kRound2;
      acc[k] = ((lane << 13) | (lane >> 19)) * kRound1;
    }
  }
  std::memcpy(lanes, acc, sizeof acc);
  return i;
}

}  // namespace

std::uint64_t FrozenFrameDetector::PixelHash(const std::uint8_t* data, std::size_t size) {
  // A 614 KB frame in some ten µs (this runs on every frame), and every
  // byte still reaches every bit of the result: the 32 lanes are folded by
  // the 64-bit mix, then the tail, then a final avalanche.
  std::uint32_t lanes[kLanes];
  for (int k = 0; k < kLanes; ++k) lanes[k] = 0x165667B1u * static_cast<std::uint32_t>(k + 1);
  std::size_t i = HashStripes(data, size, lanes);
  std::uint64_t hash = 0x27D4EB2F165667C5ULL ^ (size * kPrime1);
  for (int k = 0; k < kLanes; k += 2) {
    hash = Mix(hash, static_cast<std::uint64_t>(lanes[k]) | (static_cast<std::uint64_t>(lanes[k + 1]) << 32));
  }
  for (; i + 8 <= size; i += 8) {
    std::uint64_t word;
    std::memcpy(&word, data + i, sizeof word);
    hash = Mix(hash, word);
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
