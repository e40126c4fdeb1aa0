#pragma once
// Detects a frozen frame: a frame grabber or video link that, having lost
// the signal, delivers the last picture again under a new stamp (damage the
// paper's analog link does not list in §VI, and one CorruptFrameDetector
// cannot see: a repeated clean frame is clean). Fused as new, such a frame
// tells the estimator (§V-A) that nothing moved, so it is rejected.
//
// The cue: a camera's pixel noise makes no two frames of a live camera the
// same to the byte, in the simulator as on a real sensor (the renderer adds
// its noise per frame). So a frame whose pixels are, to the byte, those of
// the frame checked just before it is frozen. A 64-bit hash of the pixels
// stands for the previous frame (no copy kept); two different frames share
// one with probability about 2^-64, and frames that differ in one 4-byte
// word never do (every step of the hash is one to one in its input).
//
// Limitation: a scene rendered without noise (RendererOptions::clean, or
// pixel_noise 0) with nothing moving gives the same frame twice legitimately;
// it is judged frozen too, which loses nothing: it carries no news.
//
// Stateful (the previous frame of one camera): one per robot's perception,
// not thread-safe.

#include <cstddef>
#include <cstdint>

#include "omniform/vision/image_view.h"

namespace omniform::vision {

struct FrozenCheck {
  bool repeated = false;  ///< the pixels are the previous frame's, to the byte
  bool frozen() const { return repeated; }
};

class FrozenFrameDetector {
 public:
  /// Judges `image` against the frame checked before it (none before the
  /// first: not frozen), and remembers it for the next one. A view without
  /// pixels is never frozen and is not remembered.
  FrozenCheck Check(const ImageView& image);

  /// Forgets the previous frame (a camera restarted).
  void Reset() { has_previous_ = false; }

  /// The hash that stands for a frame's pixels (bytes [0, size) at `data`).
  static std::uint64_t PixelHash(const std::uint8_t* data, std::size_t size);

 private:
  bool has_previous_ = false;
  std::uint64_t previous_hash_ = 0;
  std::size_t previous_size_ = 0;
};

}  // namespace omniform::vision
