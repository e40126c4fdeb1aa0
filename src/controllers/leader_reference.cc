#include "omniform/controllers/leader_reference.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace omniform::controllers {

LeaderReference::LeaderReference(const std::vector<SegmentSpec>& segments, const Pose& start) {
  if (segments.empty()) throw std::invalid_argument("leader reference: at least one segment is required");
  segments_.reserve(segments.size());
  join_times_.push_back(0.0);
  Pose pose = start;
  for (size_t i = 0; i < segments.size(); ++i) {
    try {
      segments_.emplace_back(segments[i], pose);
    } catch (const std::invalid_argument& error) {
      throw std::invalid_argument("leader segment " + std::to_string(i) + ": " + error.what());
    }
    pose = segments_.back().end_pose();
    join_times_.push_back(join_times_.back() + segments_.back().duration());
  }
}

size_t LeaderReference::SegmentIndexAt(double t) const {
  // join_times_[i] ≤ t < join_times_[i + 1]
  const auto it = std::upper_bound(join_times_.begin(), join_times_.end() - 1, t);
  const size_t index = it == join_times_.begin() ? 0 : static_cast<size_t>(it - join_times_.begin()) - 1;
  return std::min(index, segments_.size() - 1);
}

ReferenceSample LeaderReference::At(double t) const {
  if (!(t >= 0.0)) return {segments_.front().start_pose(), {}};  // also NaN
  if (t >= Duration()) return {segments_.back().end_pose(), {}};
  const size_t index = SegmentIndexAt(t);
  return segments_[index].Sample(t - join_times_[index]);
}

}  // namespace omniform::controllers
