// The one path by which bytes from outside become messages (DESIGN.md).
//
// GuardedDecode() validates a buffer against the type's schema (see
// lcm_schema.h for the LCM 1.3.1 decoder bugs it stops) and only then calls
// the generated decode(). It never throws and never reads outside the buffer.
// DecodeCounters records, per channel, what was accepted and what rejected.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>

#include "omniform/messages/lcm_schema.h"

namespace omniform::messages {

/// Decodes `data[0, size)` into `*out` if, and only if, it is exactly one
/// well-formed `Message`. On any status but kOk, `*out` is unspecified.
template <typename Message>
DecodeStatus GuardedDecode(const void* data, size_t size, Message* out,
                           const LcmSchemaRegistry& registry = LcmSchemaRegistry::Global()) noexcept {
  try {
    // Looked up once per type and registry; a type registered later is
    // found on a later call.
    thread_local const LcmSchemaRegistry* cached_registry = nullptr;
    thread_local const LcmTypeSchema* cached_type = nullptr;
    if (cached_registry != &registry || cached_type == nullptr) {
      cached_type = registry.Find(Message::getTypeName());
      cached_registry = &registry;
      if (cached_type == nullptr) return DecodeStatus::kUnknownType;
    }
    const DecodeStatus status = registry.Validate(*cached_type, Message::getHash(), data, size);
    if (status != DecodeStatus::kOk) return status;
    const int decoded = out->decode(data, 0, static_cast<int>(size));
    return decoded == static_cast<int>(size) ? DecodeStatus::kOk : DecodeStatus::kDecodeFailed;
  } catch (...) {
    // Out of memory for a large but valid message, or a lock failure.
    return DecodeStatus::kDecodeFailed;
  }
}

/// Accepted and rejected message counts, per channel. Thread-safe.
class DecodeCounters {
 public:
  static constexpr size_t kStatusCount = static_cast<size_t>(DecodeStatus::kDecodeFailed) + 1;

  struct Channel {
    uint64_t accepted = 0;
    std::array<uint64_t, kStatusCount> by_status{};  // index: DecodeStatus; [kOk] == accepted
    uint64_t rejected() const { return by_status_total() - by_status[0]; }
    uint64_t by_status_total() const {
      uint64_t total = 0;
      for (uint64_t n : by_status) total += n;
      return total;
    }
  };

  void Record(const std::string& channel, DecodeStatus status) {
    std::lock_guard lock(mutex_);
    Count(&channels_[channel], status);
  }

  /// One channel's counts, found once: recording through it does not look
  /// the name up again (the Bus keeps one per in-process route, where the
  /// lookup was a string search per delivery). Valid while this object is.
  class Slot {
   public:
    Slot() = default;

   private:
    friend class DecodeCounters;
    explicit Slot(Channel* channel) : channel_(channel) {}
    Channel* channel_ = nullptr;
  };
  Slot SlotFor(const std::string& channel) {
    std::lock_guard lock(mutex_);
    return Slot(&channels_[channel]);  // std::map: the element stays where it is
  }
  /// As Record(channel, status) for the slot's channel.
  void Record(Slot slot, DecodeStatus status) {
    std::lock_guard lock(mutex_);
    Count(slot.channel_, status);
  }

  Channel Get(const std::string& channel) const {
    std::lock_guard lock(mutex_);
    const auto it = channels_.find(channel);
    return it == channels_.end() ? Channel{} : it->second;
  }

  std::map<std::string, Channel> Snapshot() const {
    std::lock_guard lock(mutex_);
    return channels_;
  }

  uint64_t TotalRejected() const {
    std::lock_guard lock(mutex_);
    uint64_t total = 0;
    for (const auto& [name, c] : channels_) total += c.rejected();
    return total;
  }

 private:
  static void Count(Channel* c, DecodeStatus status) {
    c->by_status[static_cast<size_t>(status)] += 1;
    if (status == DecodeStatus::kOk) c->accepted += 1;
  }

  mutable std::mutex mutex_;
  std::map<std::string, Channel> channels_;
};

}  // namespace omniform::messages
