// The one LCM connection of a process (DESIGN.md "Live objects").
//
// One lcm::LCM, one dispatch thread. Each message is decoded once per type
// through the guarded path (messages/guarded_decode.h) and posted, as an
// immutable shared message, to the mailbox of every live object subscribed
// to it; handlers then run on the subscriber's own thread, never on the
// dispatch thread. The URL picks the deployment: memq:// (one process),
// udpm:// (one process per robot), file:// (logs).
//
// In one process (memq://) the Bus by default delivers without LCM
// (BusOptions::direct_in_process): a typed message is posted, as one shared
// immutable copy (or the publisher's own shared message), straight from the
// publishing thread to every subscriber of its type, with no encoding, no
// queue copy, no decode and no hand-off through the dispatch thread: a
// camera frame costs one copy instead of three, a message one wake-up
// instead of two. What the subscribers see is what LCM would have delivered:
// the same channel regexes, per-channel order, bounded mailboxes, decode
// counters (a typed delivery counts as accepted); raw subscribers (the log)
// get the encoded bytes, encoded once and only if one is subscribed;
// subscribers of another type on the channel get the bytes through the
// guarded decode (and its refusal), as do bytes published with PublishRaw.
// A message's array count fields must agree with its arrays, as LCM's
// encoder assumes too; a subscriber of the same type gets the publisher's
// values unchecked (the guarded decode is for bytes). A channel regex
// matches the whole channel name. Messages published before Start() are
// delivered at once (LCM would queue them until then), none after Stop().
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <regex>
#include <shared_mutex>
#include <string>
#include <thread>
#include <unordered_map>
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

struct BusOptions {
  /// memq:// only: deliver in the process without LCM (see the top). False:
  /// through LCM's memq provider and the dispatch thread, as udpm:// does.
  bool direct_in_process = true;
};

/// A message as it came off the wire, for loggers and bridges.
struct RawMessage {
  std::string channel;
  int64_t receive_utime = 0;  // LCM's receive time (wall clock, microseconds)
  /// The run's clock (DESIGN.md "Time") when the Bus delivered it, in
  /// microseconds: the SimulatedClock the Bus drives (DriveClock), else the
  /// wall clock (= receive_utime). Messages delivered while simulated time
  /// stands at t carry t, so a tick's messages carry the tick's time.
  int64_t run_utime = 0;
  std::shared_ptr<const std::vector<uint8_t>> bytes;
};

class Bus {
 public:
  using SubscriptionId = uint64_t;

  /// Connects to `lcm_url` ("memq://", "udpm://239.255.76.67:7667?ttl=0", ...).
  /// Throws BusError if LCM cannot be initialized with it.
  explicit Bus(const std::string& lcm_url = "memq://", BusOptions options = {});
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
  /// Received messages LCM may hold for one subscription before the
  /// dispatch thread takes them (LCM's default is 30: less than one tick of
  /// a 10-robot team on a subscription to every channel).
  static constexpr int kLcmQueueCapacity = 4096;

  const std::string& url() const { return url_; }
  /// Whether messages are delivered in the process without LCM.
  bool direct() const { return direct_; }

  /// Encodes and publishes (in-process: posts a copy). Thread-safe. Returns
  /// false (and counts it) if LCM refused or the message cannot be encoded.
  template <typename Message>
  bool Publish(const std::string& channel, const Message& message);
  /// The same for a message the caller will not change any more: in-process
  /// subscribers get this very object (no copy).
  template <typename Message>
  bool Publish(const std::string& channel, std::shared_ptr<const Message> message);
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
    bool plain = false;  // a PlainPatterns member (no regex compiled)
    std::regex regex;    // in-process delivery: the pattern, matched whole as LCM does
    std::shared_ptr<const Subscribers> subscribers = std::make_shared<Subscribers>();
  };
  // In-process delivery of one published message: `typed` (null for raw
  // bytes) of type `hash`, and its bytes, given or made by `encode`.
  using Encoder = std::function<bool(std::vector<uint8_t>*)>;
  bool DeliverDirect(const std::string& channel, int64_t hash, const std::shared_ptr<const void>& typed,
                     const uint8_t* bytes, size_t size, const Encoder& encode);
  void AdvanceClock(const void* data, size_t size, const std::string& channel);
  // Posts one message to one channel entry's subscribers: raw ones get
  // *raw_message (made from `bytes` if still null), each decoder's get
  // `typed` if it is of their type, else the guarded decode of `bytes`.
  // `immediate`: wake each consumer now (in-process) rather than at the end
  // of the dispatch thread's burst.
  // `counts`: the channel's decode counts (null: looked up by name).
  void DeliverTo(const Subscribers& subscribers, const std::string& channel, const uint8_t* bytes, size_t size,
                 int64_t receive_utime, int64_t run_utime, const std::shared_ptr<const void>& typed, int64_t hash,
                 bool immediate, std::shared_ptr<const void>* raw_message,
                 const messages::DecodeCounters::Slot* counts = nullptr);

  SubscriptionId AddSubscriber(const std::string& channel, int64_t hash,
                               std::function<std::shared_ptr<const void>(const void*, size_t,
                                                                         messages::DecodeStatus*)>
                                   decode,
                               std::shared_ptr<Subscriber> subscriber);
  Channel& ChannelLocked(const std::string& pattern);
  void Dispatch(const lcm_recv_buf_t* buffer, const std::string& channel, Channel* entry);
  void Post(const std::shared_ptr<Subscriber>& subscriber, const std::shared_ptr<const void>& message);
  void OnClock(const lcm_recv_buf_t* buffer, const std::string& channel);
  void PostNow(const std::shared_ptr<Subscriber>& subscriber, const std::shared_ptr<const void>& message);
  void CountDrop(const std::shared_ptr<Subscriber>& subscriber);
  friend void ::OmniformBusOnMessage(const lcm_recv_buf_t*, const char*, void*);
  friend void ::OmniformBusOnClock(const lcm_recv_buf_t*, const char*, void*);
  char tsan_sync_ = 0;  // an address for ThreadSanitizer's happens-before annotations

  std::string url_;
  bool direct_ = false;
  lcm::LCM lcm_;
  mutable std::mutex mutex_;  // guards channels_, routes_, drop_counters_ and the subscriber lists
  std::map<std::string, std::unique_ptr<Channel>> channels_;
  // In-process delivery of one channel name: the channel entries whose
  // pattern matches it, as found the first time (cleared when a pattern is
  // added); their subscriber lists as of `version` (copied again when a
  // list changed since: a publish takes one pointer, not a list per entry);
  // and the name's decode counts.
  using Snapshots = std::vector<std::shared_ptr<const Subscribers>>;
  struct Route {
    std::vector<Channel*> entries;
    uint64_t version = 0;
    std::shared_ptr<const Snapshots> snapshots;
    messages::DecodeCounters::Slot counts;
  };
  std::unordered_map<std::string, Route> routes_;
  // Bumped whenever a channel entry's subscriber list is replaced.
  uint64_t subscribers_version_ = 1;
  // In-process delivery: the patterns that are plain channel names (letters,
  // digits, '_', '-', and '.', which matches any one character but a line
  // break), grouped by length and the places of their '.': a channel's
  // matches among them are one lookup a group, with its characters at those
  // places made '.'. The rest are matched by std::regex. (Matching each new
  // channel against every pattern by regex took seconds at the first tick
  // of a 1 000-robot team: ~10 channels and patterns a robot.)
  struct PlainPatterns {
    size_t length = 0;
    std::vector<size_t> wildcards;
    std::unordered_map<std::string, Channel*> by_pattern;
  };
  std::vector<PlainPatterns> plain_patterns_;
  std::vector<Channel*> regex_patterns_;
  // The entries whose pattern matches `channel`, in channels_' order.
  std::vector<Channel*> MatchLocked(const std::string& channel) const;
  // In-process delivery: a message is posted to all its subscribers (shared)
  // before the driven clock may move (exclusive). Otherwise a publisher
  // preempted between two subscribers would let the whole next tick run
  // before its second post, and that subscriber would see the clock move
  // before the message (a timer firing first): the run would depend on the
  // machine's load. Through LCM the one dispatch thread orders both.
  std::shared_mutex delivery_order_;
  std::map<SubscriptionId, std::shared_ptr<std::atomic<uint64_t>>> drop_counters_;
  std::atomic<SubscriptionId> next_id_{1};
  SimulatedClock* driven_clock_ = nullptr;
  std::atomic<bool> running_{false};
  std::atomic<bool> stopped_{false};  // Stop() was called: in-process delivery ends too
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

}  // namespace internal

/// Recycles messages of one type: a camera frame's 614 KB buffer is reused
/// instead of allocated (and page-faulted) on one thread and freed on
/// another for every frame. Holds at most `capacity` idle messages. A
/// message comes back when its last reference goes; the pool's mutex orders
/// the last holder's reads before the next Acquire()'s writes. Make it with
/// std::make_shared (it hands out weak references to itself).
template <typename Message>
class MessagePool : public std::enable_shared_from_this<MessagePool<Message>> {
 public:
  static constexpr size_t kCapacity = 8;

  /// kReset: a returned message is made a fresh one (internal::ResetForReuse,
  /// what decoding into it needs); kAsIs: left as it is, for a producer that
  /// overwrites every field (the simulator's frames: no 614 KB zeroing).
  enum class Reuse { kReset, kAsIs };
  /// Holds at most `capacity` idle messages.
  explicit MessagePool(Reuse reuse = Reuse::kReset, size_t capacity = kCapacity) : reuse_(reuse), capacity_(capacity) {}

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
    if (reuse_ == Reuse::kReset) internal::ResetForReuse(message);
    std::lock_guard lock(mutex_);
    if (idle_.size() < capacity_) idle_.push_back(std::move(owned));
  }

  const Reuse reuse_;
  const size_t capacity_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<Message>> idle_;
};

namespace internal {

/// Idle messages a publish pool keeps: a camera frame is 614 KB; the
/// others are small, and a 1 000-robot team publishes thousands a tick.
template <typename Message>
constexpr size_t PublishPoolCapacity() {
  return 256;
}
template <>
constexpr size_t PublishPoolCapacity<omniform_msgs::frame_t>() {
  return MessagePool<omniform_msgs::frame_t>::kCapacity;
}

/// One pool per message type for in-process publishing: the copy Publish
/// makes reuses a returned message's buffers (a camera frame's pixels, a
/// leader estimate's covariance rows). Kept as they are (kAsIs): Publish
/// assigns the whole message over the returned one.
template <typename Message>
MessagePool<Message>& PublishPool() {
  static const std::shared_ptr<MessagePool<Message>> pool =
      std::make_shared<MessagePool<Message>>(MessagePool<Message>::Reuse::kAsIs, PublishPoolCapacity<Message>());
  return *pool;
}

/// `message`'s LCM encoding into `out`; false if it cannot be encoded.
template <typename Message>
bool EncodeMessage(const Message& message, std::vector<uint8_t>* out) {
  const int size = message.getEncodedSize();
  if (size < 0) return false;
  out->resize(static_cast<size_t>(size));
  return message.encode(out->data(), 0, size) == size;
}

}  // namespace internal

template <typename Message>
bool Bus::Publish(const std::string& channel, const Message& message) {
  if (direct_) {
    std::shared_ptr<Message> copy = internal::PublishPool<Message>().Acquire();
    *copy = message;
    return Publish(channel, std::shared_ptr<const Message>(std::move(copy)));
  }
  thread_local std::vector<uint8_t> buffer;
  if (!internal::EncodeMessage(message, &buffer)) {
    publish_failures_.fetch_add(1);
    return false;
  }
  return PublishRaw(channel, buffer.data(), buffer.size());
}

template <typename Message>
bool Bus::Publish(const std::string& channel, std::shared_ptr<const Message> message) {
  if (!direct_) return Publish(channel, *message);
  const Message* raw = message.get();
  return DeliverDirect(channel, Message::getHash(), std::shared_ptr<const void>(std::move(message)), nullptr, 0,
                       [raw](std::vector<uint8_t>* out) { return internal::EncodeMessage(*raw, out); });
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
  auto pool = std::make_shared<MessagePool<Message>>();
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
