#pragma once
// Blobs of each colour class by run-length encoding and union-find
// (CMVision's method; paper §V "a blob extractor ... isolates teammates").
//
// Each row's class masks are cut into runs, one list per colour bit; a run
// is joined to every run of the same colour in the row above that touches it
// with 8-connectivity (horizontally, vertically or diagonally adjacent
// pixels connect — cv::connectedComponentsWithStats' default). A pixel that
// carries several colour bits belongs to one blob of each of its colours, so
// every colour's blobs are exactly the components of that colour's mask.
//
// Coordinates: pixels [px], x to the right, y down, pixel (x, y) centred at
// integer (x, y) as in OpenCV; a blob's area, bounding box and centroid equal
// cv::connectedComponentsWithStats' on the colour's mask (the sums are exact
// integers, so the centroids agree to the last bit).

#include <array>
#include <cstdint>
#include <vector>

#include "omniform/config/robot_config.h"
#include "omniform/vision/image_view.h"
#include "omniform/vision/yuv_lut_segmenter.h"

namespace omniform::vision {

/// One 8-connected component of one colour's mask.
struct Blob {
  int color = 0;              ///< colour index of the segmenter, 0..7
  int area = 0;               ///< [px] number of pixels
  double centroid_x = 0.0;    ///< [px] mean x of its pixels
  double centroid_y = 0.0;    ///< [px] mean y of its pixels
  int left = 0;               ///< [px] bounding box, as CC_STAT_LEFT/TOP/WIDTH/HEIGHT
  int top = 0;
  int width = 0;
  int height = 0;
  double variance_xx = 0.0;   ///< [px²] central second moments of its pixels
  double variance_yy = 0.0;   ///< (population variances, pixels as points)
  double covariance_xy = 0.0;
};

/// Reusable extractor: it keeps its run buffers between frames, so it is not
/// to be shared between threads (one per agent).
class RunLengthBlobExtractor {
 public:
  /// Blobs smaller than `min_area` pixels are dropped. Throws
  /// std::invalid_argument when min_area < 1.
  explicit RunLengthBlobExtractor(int min_area = 1);

  /// Segments `image` with `segmenter` row by row and extracts every colour's
  /// blobs into `blobs` (cleared first), ordered by colour, then by the
  /// raster position of each blob's first pixel. A malformed frame leaves
  /// `blobs` empty and returns its status.
  ImageStatus Extract(const YuvLutSegmenter& segmenter, const ImageView& image, std::vector<Blob>* blobs);

  /// The same from ready class masks: width * height bytes, row-major, bits
  /// at or above `num_colors` ignored. Precondition: width, height >= 0,
  /// 0 <= num_colors <= kMaxColors.
  void ExtractFromClasses(const std::uint8_t* classes, int width, int height, int num_colors,
                          std::vector<Blob>* blobs);

  int MinArea() const { return min_area_; }

 private:
  struct Run {
    int row;
    int x_begin;  // first pixel
    int x_end;    // last pixel (inclusive)
    int parent;   // union-find parent, never above the run's own index
  };
  struct ColorRuns {
    std::vector<Run> runs;
    std::size_t previous_begin = 0;  // runs of the most recent row that had any
    std::size_t previous_end = 0;
    int previous_row = -2;
  };

  void BeginFrame(int num_colors);
  void AddRow(const std::uint8_t* classes, int width, int row);
  void AddRun(int color, int row, int x_begin, int x_end);
  void JoinWithRowAbove(ColorRuns& color_runs, std::size_t current_begin, int row);
  void Finish(std::vector<Blob>* blobs);

  int min_area_;
  int num_colors_ = 0;
  std::uint8_t touched_colors_ = 0;  // colours with a run in the current row
  std::array<ColorRuns, config::kMaxColors> colors_;
  std::vector<std::uint8_t> row_classes_;
  std::vector<int> labels_;
};

}  // namespace omniform::vision
