#pragma once
// The lead robot's reference trajectory g(t) of paper §IV-A (F = (g, r, H)):
// a list of path segments (path_segment.h) followed in order from a start
// pose, each starting where and with the heading the previous one ended.
//
//   At(t), 0 ≤ t < Duration(): the pose on the segment active at t and (v, ω);
//   t ≥ Duration(): the last pose held, v = ω = 0 (configs/README.md, `leader`);
//   t < 0: the start pose, v = ω = 0.
// Position and heading are continuous at every join; v and ω are constant
// or smooth within a segment and change at a join only where the speed or the
// curvature of the two segments differ (line → arc changes ω, as on the
// paper's line-and-circle paths, Remark 1).
//
// Units: metres, seconds, radians; world frame; headings not wrapped.

#include <cstddef>
#include <vector>

#include "omniform/controllers/path_segment.h"

namespace omniform::controllers {

class LeaderReference {
 public:
  /// Throws std::invalid_argument when `segments` is empty or a segment is
  /// bad, naming it: "leader segment 2: arc: radius must be > 0, got 0".
  LeaderReference(const std::vector<SegmentSpec>& segments, const Pose& start);

  ReferenceSample At(double t) const;
  double Duration() const { return join_times_.back(); }  ///< [s] end of the last segment

  /// Index of the segment active at t (clamped to the first and last).
  size_t SegmentIndexAt(double t) const;
  /// Start time of each segment and, last, Duration(): size() + 1 entries.
  const std::vector<double>& join_times() const { return join_times_; }
  const std::vector<PathSegment>& segments() const { return segments_; }

 private:
  std::vector<PathSegment> segments_;
  std::vector<double> join_times_;
};

}  // namespace omniform::controllers
