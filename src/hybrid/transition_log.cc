#include "omniform/hybrid/transition_log.h"

#include <cmath>
#include <iomanip>
#include <iterator>
#include <sstream>
#include <utility>

namespace omniform::hybrid {

std::string FormatTransitionRecord(const TransitionRecord& record) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(3) << "t=" << record.time_s << " s "
      << (record.from_leaf.empty() ? std::string("(none)") : record.from_leaf) << " -> "
      << record.to_leaf << " [" << record.guard << "]";
  if (!std::isnan(record.value)) out << " value=" << std::defaultfloat << std::setprecision(6) << record.value;
  return out.str();
}

void TransitionLog::Append(TransitionRecord record) {
  if (records_.size() >= capacity_) {
    records_.pop_front();
    ++dropped_count_;
  }
  records_.push_back(std::move(record));
}

std::vector<TransitionRecord> TransitionLog::Drain() {
  std::vector<TransitionRecord> drained(std::make_move_iterator(records_.begin()),
                                        std::make_move_iterator(records_.end()));
  records_.clear();
  return drained;
}

}  // namespace omniform::hybrid
