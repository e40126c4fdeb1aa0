#include "omniform/vision/run_length_blob_extractor.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace omniform::vision {
namespace {

int LowestBit(unsigned mask) { return __builtin_ctz(mask); }

// Sum of squares 0² + 1² + ... + n², for n >= -1.
std::int64_t SumOfSquares(std::int64_t n) { return n * (n + 1) * (2 * n + 1) / 6; }

struct Accumulator {
  std::int64_t area = 0, sum_x = 0, sum_y = 0, sum_xx = 0, sum_yy = 0, sum_xy = 0;
  int x_min = std::numeric_limits<int>::max(), x_max = -1, y_min = std::numeric_limits<int>::max(), y_max = -1;
};

}  // namespace

RunLengthBlobExtractor::RunLengthBlobExtractor(int min_area) : min_area_(min_area) {
  if (min_area < 1) {
    throw std::invalid_argument("RunLengthBlobExtractor: min_area must be >= 1, got " + std::to_string(min_area));
  }
}

ImageStatus RunLengthBlobExtractor::Extract(const YuvLutSegmenter& segmenter, const ImageView& image,
                                            std::vector<Blob>* blobs) {
  blobs->clear();
  const ImageStatus status = CheckYuyv(image);
  if (status != ImageStatus::kOk) return status;
  BeginFrame(segmenter.NumColors());
  // One row of classes at a time stays in L1 between classifying and cutting.
  row_classes_.resize(static_cast<std::size_t>(image.width));
  const std::size_t row_bytes = 2 * static_cast<std::size_t>(image.width);
  for (int row = 0; row < image.height; ++row) {
    // A row without a classified pixel adds no run and joins nothing.
    if (segmenter.ClassifyRow(image.data + static_cast<std::size_t>(row) * row_bytes, image.width,
                              row_classes_.data())) {
      AddRow(row_classes_.data(), image.width, row);
    }
  }
  Finish(blobs);
  return ImageStatus::kOk;
}

void RunLengthBlobExtractor::ExtractFromClasses(const std::uint8_t* classes, int width, int height,
                                                int num_colors, std::vector<Blob>* blobs) {
  blobs->clear();
  BeginFrame(num_colors);
  if (width <= 0 || height <= 0) return;
  const auto keep = static_cast<std::uint8_t>((1u << num_colors) - 1u);
  row_classes_.resize(static_cast<std::size_t>(width));
  for (int row = 0; row < height; ++row) {
    const std::uint8_t* source = classes + static_cast<std::size_t>(row) * static_cast<std::size_t>(width);
    for (int x = 0; x < width; ++x) row_classes_[static_cast<std::size_t>(x)] = source[x] & keep;
    AddRow(row_classes_.data(), width, row);
  }
  Finish(blobs);
}

void RunLengthBlobExtractor::BeginFrame(int num_colors) {
  num_colors_ = num_colors;
  for (ColorRuns& color_runs : colors_) {
    color_runs.runs.clear();
    color_runs.previous_begin = color_runs.previous_end = 0;
    color_runs.previous_row = -2;
  }
}

void RunLengthBlobExtractor::AddRun(int color, int row, int x_begin, int x_end) {
  std::vector<Run>& runs = colors_[static_cast<std::size_t>(color)].runs;
  runs.push_back({row, x_begin, x_end, static_cast<int>(runs.size())});
  touched_colors_ = static_cast<std::uint8_t>(touched_colors_ | (1u << color));
}

void RunLengthBlobExtractor::AddRow(const std::uint8_t* classes, int width, int row) {
  std::array<std::size_t, config::kMaxColors> row_begin{};
  for (int c = 0; c < num_colors_; ++c) row_begin[static_cast<std::size_t>(c)] = colors_[static_cast<std::size_t>(c)].runs.size();
  touched_colors_ = 0;
  int x = 0;
  while (x < width) {
    // Skip background eight pixels at a time.
    std::uint64_t word;
    while (x + 8 <= width && (std::memcpy(&word, classes + x, 8), word == 0)) x += 8;
    while (x < width && classes[x] == 0) ++x;
    if (x >= width) break;
    // A stretch of classified pixels [begin, x).
    const int begin = x;
    const std::uint8_t first = classes[x];
    unsigned all = 0;
    bool uniform = true;
    for (; x < width && classes[x] != 0; ++x) {
      all |= classes[x];
      uniform = uniform && classes[x] == first;
    }
    if (uniform) {
      for (unsigned bits = all; bits != 0; bits &= bits - 1) AddRun(LowestBit(bits), row, begin, x - 1);
      continue;
    }
    // Mixed stretch (colours side by side or overlapping): runs per bit.
    for (unsigned bits = all; bits != 0; bits &= bits - 1) {
      const int color = LowestBit(bits);
      const unsigned bit = 1u << color;
      for (int i = begin; i < x;) {
        if ((classes[i] & bit) == 0) {
          ++i;
          continue;
        }
        const int run_begin = i;
        while (i < x && (classes[i] & bit) != 0) ++i;
        AddRun(color, row, run_begin, i - 1);
      }
    }
  }
  for (unsigned bits = touched_colors_; bits != 0; bits &= bits - 1) {
    ColorRuns& color_runs = colors_[static_cast<std::size_t>(LowestBit(bits))];
    const std::size_t current_begin = row_begin[static_cast<std::size_t>(LowestBit(bits))];
    JoinWithRowAbove(color_runs, current_begin, row);
    color_runs.previous_begin = current_begin;
    color_runs.previous_end = color_runs.runs.size();
    color_runs.previous_row = row;
  }
}

void RunLengthBlobExtractor::JoinWithRowAbove(ColorRuns& color_runs, std::size_t current_begin, int row) {
  if (color_runs.previous_row != row - 1) return;
  std::vector<Run>& runs = color_runs.runs;
  // Root of `index`, halving the path on the way. A root is the lowest index
  // of its set (unions hang the higher root under the lower), so it is the
  // set's first run in raster order.
  auto root = [&runs](int index) {
    while (runs[static_cast<std::size_t>(index)].parent != index) {
      Run& run = runs[static_cast<std::size_t>(index)];
      run.parent = runs[static_cast<std::size_t>(run.parent)].parent;
      index = run.parent;
    }
    return index;
  };
  std::size_t above = color_runs.previous_begin;
  std::size_t below = current_begin;
  const std::size_t above_end = color_runs.previous_end, below_end = runs.size();
  while (above < above_end && below < below_end) {
    const Run& upper = runs[above];
    const Run& lower = runs[below];
    // 8-connectivity: runs touch when their column spans overlap or are
    // diagonal neighbours (one column apart).
    if (upper.x_end + 1 < lower.x_begin) {
      ++above;
      continue;
    }
    if (lower.x_end + 1 < upper.x_begin) {
      ++below;
      continue;
    }
    const int upper_root = root(static_cast<int>(above));
    const int lower_root = root(static_cast<int>(below));
    if (upper_root < lower_root) {
      runs[static_cast<std::size_t>(lower_root)].parent = upper_root;
    } else if (lower_root < upper_root) {
      runs[static_cast<std::size_t>(upper_root)].parent = lower_root;
    }
    if (upper.x_end < lower.x_end) {
      ++above;
    } else {
      ++below;
    }
  }
}

void RunLengthBlobExtractor::Finish(std::vector<Blob>* blobs) {
  std::vector<Accumulator> sums;
  for (int color = 0; color < num_colors_; ++color) {
    std::vector<Run>& runs = colors_[static_cast<std::size_t>(color)].runs;
    labels_.assign(runs.size(), -1);
    sums.clear();
    for (std::size_t i = 0; i < runs.size(); ++i) {
      Run& run = runs[i];
      // Parents point to lower indices, so the parent's label already exists;
      // relabelling through it flattens the tree in one pass.
      const int label = run.parent == static_cast<int>(i) ? static_cast<int>(sums.size())
                                                          : labels_[static_cast<std::size_t>(run.parent)];
      if (label == static_cast<int>(sums.size())) sums.emplace_back();
      labels_[i] = label;
      Accumulator& sum = sums[static_cast<std::size_t>(label)];
      const std::int64_t length = run.x_end - run.x_begin + 1;
      const std::int64_t row = run.row;
      const std::int64_t sum_x = (static_cast<std::int64_t>(run.x_begin) + run.x_end) * length / 2;
      sum.area += length;
      sum.sum_x += sum_x;
      sum.sum_y += row * length;
      sum.sum_xx += SumOfSquares(run.x_end) - SumOfSquares(run.x_begin - 1);
      sum.sum_yy += row * row * length;
      sum.sum_xy += row * sum_x;
      sum.x_min = std::min(sum.x_min, run.x_begin);
      sum.x_max = std::max(sum.x_max, run.x_end);
      sum.y_min = std::min(sum.y_min, run.row);
      sum.y_max = std::max(sum.y_max, run.row);
    }
    for (const Accumulator& sum : sums) {
      if (sum.area < min_area_) continue;
      Blob blob;
      blob.color = color;
      blob.area = static_cast<int>(sum.area);
      const auto area = static_cast<double>(sum.area);
      blob.centroid_x = static_cast<double>(sum.sum_x) / area;
      blob.centroid_y = static_cast<double>(sum.sum_y) / area;
      blob.left = sum.x_min;
      blob.top = sum.y_min;
      blob.width = sum.x_max - sum.x_min + 1;
      blob.height = sum.y_max - sum.y_min + 1;
      // Central moments from integer sums: subtract in integers first
      // (A·Σx² − (Σx)², exact while it fits) so that thin blobs keep their precision.
      const auto central = [area](std::int64_t sum_ab, std::int64_t sum_a, std::int64_t sum_b, std::int64_t n) {
        const long double value = static_cast<long double>(n) * static_cast<long double>(sum_ab) -
                                  static_cast<long double>(sum_a) * static_cast<long double>(sum_b);
        return static_cast<double>(value / (static_cast<long double>(area) * static_cast<long double>(area)));
      };
      blob.variance_xx = central(sum.sum_xx, sum.sum_x, sum.sum_x, sum.area);
      blob.variance_yy = central(sum.sum_yy, sum.sum_y, sum.sum_y, sum.area);
      blob.covariance_xy = central(sum.sum_xy, sum.sum_x, sum.sum_y, sum.area);
      blobs->push_back(blob);
    }
  }
}

}  // namespace omniform::vision
