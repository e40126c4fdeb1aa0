#pragma once
// Colour segmentation of YUYV frames with look-up tables, up to 8 colours at
// once (paper §V: "YU and YV look-up tables ... segments up to 8 colors
// simultaneously"; CMVision's class bitmasks).
//
// Each colour c is a box of closed intervals [y_min, y_max] x [u_min, u_max]
// x [v_min, v_max] (config::ColorConfig). Bit c of a table entry says whether
// that channel value lies in colour c's interval, so a pixel's class mask is
//
//     mask(y, u, v) = Y[y] & U[u] & V[v]      (bit c set: the pixel is colour c)
//
// A box is a product of intervals, so the paper's 2-D YU and YV tables
// factor exactly into these three 256-entry tables (768 bytes, always in L1);
// colours may overlap, a pixel then carries several bits.
//
// Chroma of a YUYV pair: both pixels of a pair (Y0 U Y1 V) are classified
// with the pair's own U and V and their own Y — the nearest-neighbour 4:2:2
// up-sampling that OpenCV's COLOR_YUV2BGR_YUYV also uses. No chroma is
// interpolated across pairs, so a pixel's class depends on its pair only
// and a blob's horizontal edges cannot be shifted by a neighbour's colour.
//
// Speed: most of a frame is floor, walls and the black outside the mirror,
// whose chroma is near grey. The constructor finds a chroma box round grey
// (128, 128) that no colour's (U, V) box meets (grown from grey one step at
// a time while it stays clear; none when a colour holds grey itself), so
// that ClassifyRow passes 16 pixels whose pairs all lie in it as class 0
// after one vector test, and reads the tables only for the others.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "omniform/config/robot_config.h"
#include "omniform/vision/image_view.h"

namespace omniform::vision {

class YuvLutSegmenter {
 public:
  /// Builds the tables. Throws std::invalid_argument naming the colour when
  /// there are more than config::kMaxColors colours or an interval is not
  /// within [0, 255] with min <= max.
  explicit YuvLutSegmenter(const std::vector<config::ColorConfig>& colors);

  int NumColors() const { return static_cast<int>(names_.size()); }
  const std::string& ColorName(int color) const { return names_.at(static_cast<std::size_t>(color)); }
  /// Index of the colour called `name`, or -1.
  int ColorIndex(const std::string& name) const;

  /// Class mask of one YUV pixel.
  std::uint8_t ClassOf(std::uint8_t y, std::uint8_t u, std::uint8_t v) const {
    return static_cast<std::uint8_t>(y_table_[y] & u_table_[u] & v_table_[v]);
  }

  /// Class masks of one row: `yuyv` holds 2 * width bytes, `classes` receives
  /// width bytes. Returns whether any pixel has a class (false: the row is
  /// all 0). Precondition: width even and >= 0.
  bool ClassifyRow(const std::uint8_t* yuyv, int width, std::uint8_t* classes) const;

  /// The chroma box round grey that no colour meets (see Speed above):
  /// [u_min, u_max] x [v_min, v_max], or nullopt when there is none.
  struct ChromaBox {
    std::uint8_t u_min, u_max, v_min, v_max;
  };
  const std::optional<ChromaBox>& BackgroundChroma() const { return background_; }

  /// Class masks of a whole frame, width * height bytes row-major in
  /// `classes` (resized). On a status other than kOk `classes` is cleared.
  ImageStatus Classify(const ImageView& image, std::vector<std::uint8_t>* classes) const;

 private:
  std::array<std::uint8_t, 256> y_table_{};
  std::array<std::uint8_t, 256> u_table_{};
  std::array<std::uint8_t, 256> v_table_{};
  std::vector<std::string> names_;
  std::optional<ChromaBox> background_;
};

}  // namespace omniform::vision
