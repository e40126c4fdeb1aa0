// The one LCM connection of a process (DESIGN.md "Live objects").
//
// One lcm::LCM, one dispatch thread. Each message is decoded once per type
// through the guarded path (messages/guarded_decode.h) and posted, as an
// immutable shared message, to the mailbox of every live object subscribed
// to it; handlers then run on the subscriber's own thread, never on the
// dispatch thread. The URL picks the deployment: memq:// (one process),
// udpm:// (one process per robot), file:// (logs).
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "omniform/agents/clock.h"
#include "omniform/agents/mailbox.h"
#include "omniform/messages/guarded_decode.h"
#include "omniform/messages/messages.h"

extern "C" void OmniformBusOnMessage(const lcm_recv_buf_t* buffer, const char* channel, void* entry);
extern "C" void OmniformBusOnClock(const lcm_recv_buf_t* buffer, const char* channel, void* bus);

namespace omniform::agents {

class BusError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SubscribeOptions {
  /// 0: every message is kept. N > 0: at most N messages of this subscription
  /// wait in the mailbox; older ones are dropped and counted (e.g. N = 1 for
  /// camera frames, so that a slow extractor always works on the latest).
  size_t max_queued = 0;
};

/// A message as it came off the wire, for loggers and bridges.
struct RawMessage {
  std::string channel;
  int64_t receive_utime = 0;  // LCM's receive time (wall clock, microseconds)
  std::shared_ptr<const std::vector<uint8_t>> bytes;
};

class Bus {
 public:
  using SubscriptionId = uint64_t;

  /// Connects to `lcm_url` ("memq://", "udpm://239.255.76.67:7667?ttl=0", ...).
  /// Throws BusError if LCM cannot be initialized with it.
  explicit Bus(const std::string& lcm_url = "memq://");
  ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  void Start();
  /// Stops and joins the dispatch thread; returns within about 60 ms.
  void Stop();

  /// The dispatch thread handles up to kMaxBurst messages, or kMaxBurstBytes,
  /// that are already waiting before it wakes their consumers: under load
  /// one wake-up serves a burst of small messages; the first message of a
  /// burst, and a large one such as a camera frame, is handed over at once.
  static constexpr int kMaxBurst = 64;
  static constexpr size_t kMaxBurstBytes = 64 * 1024;

  const std::string& url() const { return url_; }

  /// Encodes and publishes. Thread-safe. Returns false (and counts it) if LCM refused.
  template <typename Message>
  bool Publish(const std::string& channel, const Message& message);
  bool PublishRaw(const std::string& channel, const void* data, size_t size);

  /// Delivers every well-formed `Message` on `channel` (an LCM channel regex)
  /// to `handler`, run by whoever takes it from `mailbox`. Thread-safe.
  template <typename Message>
  SubscriptionId Subscribe(const std::string& channel, std::shared_ptr<Mailbox> mailbox,
                           std::function<void(const Message&)> handler, SubscribeOptions options = {});
  /// Delivers every message on `channel` undecoded.
  SubscriptionId SubscribeRaw(const std::string& channel, std::shared_ptr<Mailbox> mailbox,
                              std::function<void(const RawMessage&)> handler,
                              SubscribeOptions options = {});
  /// After it returns no new delivery is posted for `id`.
  void Unsubscribe(SubscriptionId id);

  /// SIM.CLOCK messages advance `clock`, on the dispatch thread, before any
  /// later message is posted. Call before Start().
  void DriveClock(SimulatedClock* clock);

  const messages::DecodeCounters& decode_counters() const { return decode_counters_; }
  uint64_t published() const { return published_.load(); }
  uint64_t publish_failures() const { return publish_failures_.load(); }
  /// Messages dropped because a subscriber's mailbox held max_queued already.
  uint64_t dropped() const { return dropped_.load(); }
  /// The same, for one subscription (0 for an unknown id).
  uint64_t dropped(SubscriptionId id) const;

 private:
  // Type-erased delivery: `deliver` gets the decoded message (or the raw one).
  struct Subscriber {
    SubscriptionId id = 0;
    std::shared_ptr<Mailbox> mailbox;
    size_t max_queued = 0;
    std::function<void(const std::shared_ptr<const void>&)> deliver;
    std::shared_ptr<std::atomic<uint64_t>> dropped = std::make_shared<std::atomic<uint64_t>>(0);
  };
  struct Decoder {
    int64_t hash = 0;
    std::function<std::shared_ptr<const void>(const void*, size_t, messages::DecodeStatus*)> decode;
    std::vector<std::shared_ptr<Subscriber>> subscribers;
  };
  // What the dispatch thread reads: replaced whole on every change (copy on
  // write), so that dispatching takes the lock only to copy one pointer.
  struct Subscribers {
    std::vector<Decoder> decoders;
    std::vector<std::shared_ptr<Subscriber>> raw_subscribers;
  };
  struct Channel {
    Bus* bus = nullptr;
    std::string pattern;
    std::shared_ptr<const Subscribers> subscribers = std::make_shared<Subscribers>();
  };

  SubscriptionId AddSubscriber(const std::string& channel, int64_t hash,
                               std::function<std::shared_ptr<const void>(const void*, size_t,
                                                                         messages::DecodeStatus*)>
                                   decode,
                               std::shared_ptr<Subscriber> subscriber);
  Channel& ChannelLocked(const std::string& pattern);
  void Dispatch(const lcm_recv_buf_t* buffer, const std::string& channel, Channel* entry);
  void Post(const std::shared_ptr<Subscriber>& subscriber, const std::shared_ptr<const void>& message);
  void OnClock(const lcm_recv_buf_t* buffer, const std::string& channel);
  friend void ::OmniformBusOnMessage(const lcm_recv_buf_t*, const char*, void*);
  friend void ::OmniformBusOnClock(const lcm_recv_buf_t*, const char*, void*);
  char tsan_sync_ = 0;  // an address for ThreadSanitizer's happens-before annotations

  std::string url_;
  lcm::LCM lcm_;
  mutable std::mutex mutex_;  // guards channels_, drop_counters_ and the subscriber lists
  std::map<std::string, std::unique_ptr<Channel>> channels_;
  std::map<SubscriptionId, std::shared_ptr<std::atomic<uint64_t>>> drop_counters_;
  std::atomic<SubscriptionId> next_id_{1};
  SimulatedClock* driven_clock_ = nullptr;
  std::atomic<bool> running_{false};
  std::thread dispatch_thread_;
  // Consumers posted to during the current burst, woken when it ends
  // (dispatch thread only).
  std::vector<std::shared_ptr<Mailbox>> to_notify_;
  size_t burst_bytes_ = 0;
  int burst_messages_ = 0;
  void NotifyBurst();
  messages::DecodeCounters decode_counters_;
  std::atomic<uint64_t> published_{0};
  std::atomic<uint64_t> publish_failures_{0};
  std::atomic<uint64_t> dropped_{0};
};

// ------------------------------------------------------------------ templates

namespace internal {

/// Makes a recycled message what a new one is before it is decoded into:
/// lcm-gen's decode() leaves an array untouched when its count is 0, so a
/// reused message would otherwise carry the previous message's elements
/// (an empty frame would arrive with the last frame's pixels). Default:
/// a fresh message. A camera frame keeps its buffer's capacity (the point of
/// the pool): only its one array is emptied.
template <typename Message>
void ResetForReuse(Message* message) {
  *message = Message();
}
inline void ResetForReuse(omniform_msgs::frame_t* frame) {
  std::vector<uint8_t> keep = std::move(frame->data);
  keep.clear();
  *frame = omniform_msgs::frame_t();
  frame->data = std::move(keep);
}

/// Recycles decoded messages of one type: a camera frame's 614 KB buffer is
/// reused instead of allocated (and page-faulted) on one thread and freed on
/// another for every frame. Holds at most kCapacity idle messages.
template <typename Message>
class MessagePool : public std::enable_shared_from_this<MessagePool<Message>> {
 public:
  static constexpr size_t kCapacity = 8;

  /// A message to decode into; when the last reference goes it comes back here.
  std::shared_ptr<Message> Acquire() {
    Message* message = nullptr;
    {
      std::lock_guard lock(mutex_);
      if (!idle_.empty()) {
        message = idle_.back().release();
        idle_.pop_back();
      }
    }
    if (message == nullptr) message = new Message();
    std::weak_ptr<MessagePool> pool = this->shared_from_this();
    return std::shared_ptr<Message>(message, [pool](Message* m) {
      if (auto p = pool.lock()) {
        p->Release(m);
      } else {
        delete m;
      }
    });
  }

 private:
  void Release(Message* message) {
    std::unique_ptr<Message> owned(message);
    ResetForReuse(message);
    std::lock_guard lock(mutex_);
    if (idle_.size() < kCapacity) idle_.push_back(std::move(owned));
  }

  std::mutex mutex_;
  std::vector<std::unique_ptr<Message>> idle_;
};

}  // namespace internal

template <typename Message>
bool Bus::Publish(const std::string& channel, const Message& message) {
  thread_local std::vector<uint8_t> buffer;
  const int size = message.getEncodedSize();
  if (size < 0) {
    publish_failures_.fetch_add(1);
    return false;
  }
  buffer.resize(static_cast<size_t>(size));
  if (message.encode(buffer.data(), 0, size) != size) {
    publish_failures_.fetch_add(1);
    return false;
  }
  return PublishRaw(channel, buffer.data(), buffer.size());
}

template <typename Message>
Bus::SubscriptionId Bus::Subscribe(const std::string& channel, std::shared_ptr<Mailbox> mailbox,
                                   std::function<void(const Message&)> handler,
                                   SubscribeOptions options) {
  auto subscriber = std::make_shared<Subscriber>();
  subscriber->mailbox = std::move(mailbox);
  subscriber->max_queued = options.max_queued;
  subscriber->deliver = [handler = std::move(handler)](const std::shared_ptr<const void>& message) {
    handler(*static_cast<const Message*>(message.get()));
  };
  auto pool = std::make_shared<internal::MessagePool<Message>>();
  auto decode = [pool](const void* data, size_t size,
                       messages::DecodeStatus* status) -> std::shared_ptr<const void> {
    std::shared_ptr<Message> message = pool->Acquire();
    *status = messages::GuardedDecode(data, size, message.get());
    if (*status != messages::DecodeStatus::kOk) return nullptr;
    return message;
  };
  return AddSubscriber(channel, Message::getHash(), std::move(decode), std::move(subscriber));
}

}  // namespace omniform::agents
