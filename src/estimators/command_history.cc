#include "omniform/estimators/command_history.h"

#include <algorithm>
#include <stdexcept>

namespace omniform::estimators {

CommandHistory::CommandHistory(int64_t stale_age_us, std::size_t capacity)
    : stale_age_us_(stale_age_us), capacity_(capacity) {
  if (stale_age_us <= 0) throw std::invalid_argument("CommandHistory: stale age must be > 0");
  if (capacity < 1) throw std::invalid_argument("CommandHistory: capacity must be >= 1");
}

void CommandHistory::Add(int64_t utime, const FollowerCommand& command) {
  const auto at = std::upper_bound(commands_.begin(), commands_.end(), utime,
                                   [](int64_t t, const TimedCommand& c) { return t < c.utime; });
  commands_.insert(at, TimedCommand{utime, command});
  while (commands_.size() > capacity_) commands_.pop_front();
}

FollowerCommand CommandHistory::At(int64_t utime) const {
  const TimedCommand* in_force = nullptr;
  for (const TimedCommand& c : commands_) {
    if (c.utime > utime) break;
    in_force = &c;
  }
  if (in_force == nullptr || utime - in_force->utime >= stale_age_us_) return {};
  return in_force->command;
}

CommandPieces CommandHistory::Pieces(int64_t from, int64_t to) {
  std::vector<int64_t> breaks{from};
  for (std::size_t k = 0; k < commands_.size(); ++k) {
    const int64_t start = commands_[k].utime;
    if (start > from && start < to) breaks.push_back(start);
    const int64_t expiry = start + stale_age_us_;
    const bool superseded = k + 1 < commands_.size() && commands_[k + 1].utime <= expiry;
    if (!superseded && expiry > from && expiry < to) breaks.push_back(expiry);
  }
  breaks.push_back(to);
  std::sort(breaks.begin(), breaks.end());
  breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());
  CommandPieces pieces;
  for (std::size_t k = 0; k + 1 < breaks.size(); ++k) {
    pieces.emplace_back(static_cast<double>(breaks[k + 1] - breaks[k]) * 1e-6, At(breaks[k]));
  }
  ForgetBefore(to);
  return pieces;
}

void CommandHistory::ForgetBefore(int64_t utime) {
  while (commands_.size() > 1 && commands_[1].utime <= utime) commands_.pop_front();
}

}  // namespace omniform::estimators
