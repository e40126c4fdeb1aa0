#pragma once
// Zero-order hold over messages sorted by utime (private to the report).
#include <algorithm>
#include <cstdint>
#include <map>
#include <vector>

namespace omniform::report {

/// Pointers to `messages`, sorted by utime; equal utimes keep log order.
template <typename Message>
std::vector<const Message*> SortedByTime(const std::vector<const Message*>& messages) {
  std::vector<const Message*> sorted = messages;
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const Message* a, const Message* b) { return a->utime < b->utime; });
  return sorted;
}

/// Groups `all` by key(message) and sorts each group by utime.
template <typename Key, typename Message, typename KeyOf>
std::map<Key, std::vector<const Message*>> GroupByTime(const std::vector<Message>& all, KeyOf key_of) {
  std::map<Key, std::vector<const Message*>> groups;
  for (const Message& m : all) groups[key_of(m)].push_back(&m);
  for (auto& [key, group] : groups) group = SortedByTime(group);
  return groups;
}

/// The last message with utime ≤ `utime` (the last published of equal
/// stamps), or nullptr; also nullptr when it is older than `max_age_us`
/// (a negative max_age_us holds for ever).
template <typename Message>
const Message* LatestAtOrBefore(const std::vector<const Message*>& sorted, int64_t utime, int64_t max_age_us) {
  const auto it = std::upper_bound(sorted.begin(), sorted.end(), utime,
                                   [](int64_t u, const Message* m) { return u < m->utime; });
  if (it == sorted.begin()) return nullptr;
  const Message* found = *(it - 1);
  if (max_age_us >= 0 && utime - found->utime > max_age_us) return nullptr;
  return found;
}

/// As LatestAtOrBefore, in the group `key` of `groups`.
template <typename Key, typename Message>
const Message* LatestIn(const std::map<Key, std::vector<const Message*>>& groups, const Key& key, int64_t utime,
                        int64_t max_age_us) {
  const auto it = groups.find(key);
  return it == groups.end() ? nullptr : LatestAtOrBefore(it->second, utime, max_age_us);
}

}  // namespace omniform::report
