#include "omniform/agents/bus.h"

#include <algorithm>
#include <chrono>
#include <shared_mutex>

#include "omniform/messages/messages.h"

// LCM's memq:// provider hands a message from the publishing thread to the
// dispatch thread through GLib's locks, which ThreadSanitizer cannot see (GLib
// is not instrumented). Publishing releases, and the dispatch callback
// acquires, one address, which is exactly the order the queue guarantees.
#if defined(__SANITIZE_THREAD__)
extern "C" void __tsan_acquire(void* address);
extern "C" void __tsan_release(void* address);
#define OMNIFORM_TSAN_ACQUIRE(address) __tsan_acquire(address)
#define OMNIFORM_TSAN_RELEASE(address) __tsan_release(address)
#else
#define OMNIFORM_TSAN_ACQUIRE(address) static_cast<void>(address)
#define OMNIFORM_TSAN_RELEASE(address) static_cast<void>(address)
#endif

namespace omniform::agents {

namespace {
// How long the dispatch thread blocks in LCM before it looks at running_.
constexpr int kDispatchPollMs = 50;

// A channel name as LCM's regex sees it: only letters, digits, '_', '-'
// (themselves) and '.' (any character but a line break).
bool IsPlainPattern(const std::string& pattern) {
  return !pattern.empty() && std::all_of(pattern.begin(), pattern.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
           c == '.';
  });
}
}  // namespace

Bus::Bus(const std::string& lcm_url, BusOptions options)
    : url_(lcm_url), direct_(options.direct_in_process && lcm_url.rfind("memq://", 0) == 0), lcm_(lcm_url) {
  if (!lcm_.good()) {
    throw BusError("cannot open LCM with URL '" + lcm_url +
                   "' (expected memq://, udpm://GROUP:PORT?ttl=N or file://PATH?mode=r|w)");
  }
}

Bus::~Bus() { Stop(); }

void Bus::Start() {
  stopped_.store(false, std::memory_order_release);
  if (running_.exchange(true)) return;
  dispatch_thread_ = std::thread([this] {
    while (running_.load(std::memory_order_acquire)) {
      // Returns 0 on timeout, > 0 after dispatching one message, < 0 on error;
      // an error (a broken socket) must not spin the CPU.
      const int handled = lcm_.handleTimeout(kDispatchPollMs);
      if (handled < 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(kDispatchPollMs));
        continue;
      }
      for (int burst = 1; handled > 0 && burst < kMaxBurst && lcm_.handleTimeout(0) > 0; ++burst) {
      }
      NotifyBurst();
    }
  });
}

void Bus::Stop() {
  stopped_.store(true, std::memory_order_release);
  running_.store(false, std::memory_order_release);
  if (dispatch_thread_.joinable()) dispatch_thread_.join();
}

bool Bus::PublishRaw(const std::string& channel, const void* data, size_t size) {
  if (direct_) {
    return DeliverDirect(channel, 0, nullptr, static_cast<const uint8_t*>(data), size, nullptr);
  }
  OMNIFORM_TSAN_RELEASE(&tsan_sync_);
  if (size > static_cast<size_t>(INT32_MAX) ||
      lcm_.publish(channel, data, static_cast<unsigned int>(size)) != 0) {
    publish_failures_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  published_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

Bus::Channel& Bus::ChannelLocked(const std::string& pattern) {
  auto it = channels_.find(pattern);
  if (it != channels_.end()) return *it->second;
  auto entry = std::make_unique<Channel>();
  entry->bus = this;
  entry->pattern = pattern;
  entry->plain = IsPlainPattern(pattern);
  if (!entry->plain) {
    try {
      entry->regex = std::regex(pattern, std::regex::ECMAScript | std::regex::optimize);
    } catch (const std::regex_error& e) {
      throw BusError("'" + pattern + "' is not a valid channel regex: " + e.what());
    }
  }
  Channel* raw = entry.get();
  channels_.emplace(pattern, std::move(entry));
  if (raw->plain) {
    std::vector<size_t> wildcards;
    for (size_t i = 0; i < pattern.size(); ++i) {
      if (pattern[i] == '.') wildcards.push_back(i);
    }
    auto group = std::find_if(plain_patterns_.begin(), plain_patterns_.end(), [&](const PlainPatterns& g) {
      return g.length == pattern.size() && g.wildcards == wildcards;
    });
    if (group == plain_patterns_.end()) {
      plain_patterns_.push_back(PlainPatterns{pattern.size(), std::move(wildcards), {}});
      group = plain_patterns_.end() - 1;
    }
    group->by_pattern.emplace(pattern, raw);
  } else {
    regex_patterns_.push_back(raw);
  }
  routes_.clear();
  // LCM subscriptions are never removed: an empty entry costs nothing, and
  // unsubscribing while the dispatch thread is inside handle() is not safe
  // in every LCM provider.
  lcm_subscription_t* subscription =
      lcm_subscribe(lcm_.getUnderlyingLCM(), pattern.c_str(), &OmniformBusOnMessage, raw);
  if (subscription == nullptr) {
    throw BusError("LCM refused a subscription to '" + pattern + "' (not a valid channel regex?)");
  }
  // LCM queues at most 30 received messages per subscription and drops the
  // rest unseen, before the Bus can count them: a subscription to many
  // channels (a log recorder's) lost messages at every tick of a 10-robot
  // team. Room for kLcmQueueCapacity; the Bus's own queues bound the rest.
  lcm_subscription_set_queue_capacity(subscription, kLcmQueueCapacity);
  return *raw;
}

Bus::SubscriptionId Bus::AddSubscriber(
    const std::string& channel, int64_t hash,
    std::function<std::shared_ptr<const void>(const void*, size_t, messages::DecodeStatus*)> decode,
    std::shared_ptr<Subscriber> subscriber) {
  subscriber->id = next_id_.fetch_add(1);
  std::lock_guard lock(mutex_);
  Channel& entry = ChannelLocked(channel);
  auto next = std::make_shared<Subscribers>(*entry.subscribers);
  auto decoder = std::find_if(next->decoders.begin(), next->decoders.end(),
                              [hash](const Decoder& d) { return d.hash == hash; });
  if (decoder == next->decoders.end()) {
    next->decoders.push_back(Decoder{hash, std::move(decode), {}});
    decoder = next->decoders.end() - 1;
  }
  decoder->subscribers.push_back(subscriber);
  entry.subscribers = std::move(next);
  ++subscribers_version_;
  drop_counters_[subscriber->id] = subscriber->dropped;
  return subscriber->id;
}

Bus::SubscriptionId Bus::SubscribeRaw(const std::string& channel, std::shared_ptr<Mailbox> mailbox,
                                      std::function<void(const RawMessage&)> handler,
                                      SubscribeOptions options) {
  auto subscriber = std::make_shared<Subscriber>();
  subscriber->id = next_id_.fetch_add(1);
  subscriber->mailbox = std::move(mailbox);
  subscriber->max_queued = options.max_queued;
  subscriber->deliver = [handler = std::move(handler)](const std::shared_ptr<const void>& message) {
    handler(*static_cast<const RawMessage*>(message.get()));
  };
  std::lock_guard lock(mutex_);
  Channel& entry = ChannelLocked(channel);
  auto next = std::make_shared<Subscribers>(*entry.subscribers);
  next->raw_subscribers.push_back(subscriber);
  entry.subscribers = std::move(next);
  ++subscribers_version_;
  drop_counters_[subscriber->id] = subscriber->dropped;
  return subscriber->id;
}

void Bus::Unsubscribe(SubscriptionId id) {
  std::lock_guard lock(mutex_);
  const auto matches = [id](const std::shared_ptr<Subscriber>& s) { return s->id == id; };
  for (auto& [pattern, entry] : channels_) {
    // Copy-on-write only the channels that hold it: copying every channel's
    // lists made tearing down n robots' agents O(n²) (1 000 robots: a minute).
    const Subscribers& current = *entry->subscribers;
    bool holds = std::any_of(current.raw_subscribers.begin(), current.raw_subscribers.end(), matches);
    for (const Decoder& decoder : current.decoders) {
      holds = holds || std::any_of(decoder.subscribers.begin(), decoder.subscribers.end(), matches);
    }
    if (!holds) continue;
    auto next = std::make_shared<Subscribers>(current);
    auto& raw = next->raw_subscribers;
    raw.erase(std::remove_if(raw.begin(), raw.end(), matches), raw.end());
    for (Decoder& decoder : next->decoders) {
      auto& subs = decoder.subscribers;
      subs.erase(std::remove_if(subs.begin(), subs.end(), matches), subs.end());
    }
    entry->subscribers = std::move(next);
    ++subscribers_version_;
  }
}

std::vector<Bus::Channel*> Bus::MatchLocked(const std::string& channel) const {
  std::vector<Channel*> matches;
  // No plain pattern matches a line break: its letters are not one, its '.'
  // does not match one.
  if (channel.find_first_of("\r\n") == std::string::npos) {
    std::string key;
    for (const PlainPatterns& group : plain_patterns_) {
      if (group.length != channel.size()) continue;
      key = channel;
      for (size_t i : group.wildcards) key[i] = '.';
      const auto found = group.by_pattern.find(key);
      if (found != group.by_pattern.end()) matches.push_back(found->second);
    }
  }
  for (Channel* entry : regex_patterns_) {
    if (std::regex_match(channel, entry->regex)) matches.push_back(entry);
  }
  std::sort(matches.begin(), matches.end(), [](const Channel* a, const Channel* b) { return a->pattern < b->pattern; });
  return matches;
}

void Bus::DriveClock(SimulatedClock* clock) {
  driven_clock_ = clock;
  lcm_subscribe(lcm_.getUnderlyingLCM(), messages::kSimClockChannel, &OmniformBusOnClock, this);
}

void Bus::OnClock(const lcm_recv_buf_t* buffer, const std::string& channel) {
  AdvanceClock(buffer->data, buffer->data_size, channel);
}

void Bus::AdvanceClock(const void* data, size_t size, const std::string& channel) {
  omniform_msgs::sim_clock_t tick;
  const messages::DecodeStatus status = messages::GuardedDecode(data, size, &tick);
  if (status != messages::DecodeStatus::kOk) {
    decode_counters_.Record(channel + " (clock)", status);
    return;
  }
  if (driven_clock_ != nullptr) driven_clock_->Advance(tick.utime);
}

void Bus::NotifyBurst() {
  for (const auto& mailbox : to_notify_) mailbox->NotifyIfWaiting();
  to_notify_.clear();
  burst_bytes_ = 0;
  burst_messages_ = 0;
}

void Bus::Dispatch(const lcm_recv_buf_t* buffer, const std::string& channel, Channel* entry) {
  std::shared_ptr<const Subscribers> snapshot;
  {
    std::lock_guard lock(mutex_);
    snapshot = entry->subscribers;
  }
  std::shared_ptr<const void> raw_message;
  // The dispatch thread is the one that advances a driven clock (OnClock),
  // so the time read here is the time at which this message came in.
  const int64_t run_utime = driven_clock_ != nullptr ? driven_clock_->NowMicros() : buffer->recv_utime;
  DeliverTo(*snapshot, channel, static_cast<const uint8_t*>(buffer->data), buffer->data_size, buffer->recv_utime,
            run_utime, nullptr, 0, /*immediate=*/false, &raw_message);
  burst_bytes_ += buffer->data_size;
  ++burst_messages_;
  if (burst_bytes_ >= kMaxBurstBytes) NotifyBurst();
}

bool Bus::DeliverDirect(const std::string& channel, int64_t hash, const std::shared_ptr<const void>& typed,
                        const uint8_t* bytes, size_t size, const Encoder& encode) {
  if (typed && !encode) return false;
  // As through LCM, where the dispatch thread is gone: nothing is delivered
  // once the Bus is stopped.
  if (stopped_.load(std::memory_order_acquire)) return false;
  std::shared_ptr<const Snapshots> route_snapshots;
  messages::DecodeCounters::Slot counts;
  {
    std::lock_guard lock(mutex_);
    auto found = routes_.find(channel);
    if (found == routes_.end()) {
      found = routes_.emplace(channel, Route{MatchLocked(channel), 0, nullptr, decode_counters_.SlotFor(channel)}).first;
    }
    Route& route = found->second;
    if (route.version != subscribers_version_) {
      auto snapshots = std::make_shared<Snapshots>();
      snapshots->reserve(route.entries.size());
      for (Channel* entry : route.entries) snapshots->push_back(entry->subscribers);
      route.snapshots = std::move(snapshots);
      route.version = subscribers_version_;
    }
    route_snapshots = route.snapshots;
    counts = route.counts;
  }
  const Snapshots& snapshots = *route_snapshots;
  const bool clock = driven_clock_ != nullptr && channel == messages::kSimClockChannel;
  // The bytes, made before anything is posted (so that a message that cannot
  // be encoded reaches nobody) and only when somebody needs them: the clock,
  // a raw subscriber, a subscriber of another type.
  bool need_bytes = !typed || clock;
  for (const auto& snapshot : snapshots) {
    if (!snapshot->raw_subscribers.empty()) need_bytes = true;
    for (const Decoder& decoder : snapshot->decoders) {
      if (!decoder.subscribers.empty() && decoder.hash != hash) need_bytes = true;
    }
  }
  std::vector<uint8_t> encoded;
  if (need_bytes && typed) {
    if (!encode(&encoded)) {
      publish_failures_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    bytes = encoded.data();
    size = encoded.size();
  }
  if (size > static_cast<size_t>(INT32_MAX)) {
    publish_failures_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  // A clock message advances the clock and reaches its subscribers before
  // anything else is posted (exclusive), as on the dispatch thread; any
  // other message reaches all its subscribers before the clock can move
  // (shared).
  std::unique_lock<std::shared_mutex> exclusive(delivery_order_, std::defer_lock);
  std::shared_lock<std::shared_mutex> shared(delivery_order_, std::defer_lock);
  if (clock) {
    exclusive.lock();
    AdvanceClock(bytes, size, channel);
  } else {
    shared.lock();
  }
  const int64_t receive_utime = std::chrono::duration_cast<std::chrono::microseconds>(
                                    std::chrono::system_clock::now().time_since_epoch())
                                    .count();
  // Read under delivery_order_: a driven clock cannot move until this
  // message is posted to every subscriber.
  const int64_t run_utime = driven_clock_ != nullptr ? driven_clock_->NowMicros() : receive_utime;
  std::shared_ptr<const void> raw_message;
  for (const auto& snapshot : snapshots) {
    DeliverTo(*snapshot, channel, bytes, size, receive_utime, run_utime, typed, hash, /*immediate=*/true,
              &raw_message, &counts);
  }
  published_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

void Bus::DeliverTo(const Subscribers& subscribers, const std::string& channel, const uint8_t* bytes, size_t size,
                    int64_t receive_utime, int64_t run_utime, const std::shared_ptr<const void>& typed,
                    int64_t hash, bool immediate, std::shared_ptr<const void>* raw_message,
                    const messages::DecodeCounters::Slot* counts) {
  const auto post = [this, immediate](const std::shared_ptr<Subscriber>& subscriber,
                                      const std::shared_ptr<const void>& message) {
    if (immediate) {
      PostNow(subscriber, message);
    } else {
      Post(subscriber, message);
    }
  };
  if (!subscribers.raw_subscribers.empty()) {
    if (!*raw_message) {  // made once for every channel entry the message matches
      auto raw = std::make_shared<RawMessage>();
      raw->channel = channel;
      raw->receive_utime = receive_utime;
      raw->run_utime = run_utime;
      raw->bytes = std::make_shared<const std::vector<uint8_t>>(bytes, bytes + size);
      *raw_message = std::move(raw);
    }
    for (const auto& subscriber : subscribers.raw_subscribers) post(subscriber, *raw_message);
  }
  for (const Decoder& decoder : subscribers.decoders) {
    if (decoder.subscribers.empty()) continue;
    messages::DecodeStatus status = messages::DecodeStatus::kOk;
    // The publisher's own object for its type; the guarded decode otherwise.
    const std::shared_ptr<const void> message =
        typed && decoder.hash == hash ? typed : decoder.decode(bytes, size, &status);
    if (counts != nullptr) {
      decode_counters_.Record(*counts, status);
    } else {
      decode_counters_.Record(channel, status);
    }
    if (!message) continue;
    for (const auto& subscriber : decoder.subscribers) post(subscriber, message);
  }
}

void Bus::PostNow(const std::shared_ptr<Subscriber>& subscriber, const std::shared_ptr<const void>& message) {
  bool dropped = false;
  auto run = [subscriber, message] { subscriber->deliver(message); };
  if (HeldWakeUps* held = HeldWakeUps::OnThisThread()) {
    // A pool worker's turns (Executor): a thread of its own asleep is woken
    // once for the messages of a few turns.
    if (subscriber->mailbox->PostHoldingWaiter(subscriber->id, std::move(run), subscriber->max_queued, &dropped) ==
        Mailbox::QuietPost::kQueuedWaiterAsleep) {
      held->Hold(subscriber->mailbox);
    }
  } else {
    subscriber->mailbox->Post(subscriber->id, std::move(run), subscriber->max_queued, &dropped);
  }
  if (dropped) CountDrop(subscriber);
}

void Bus::CountDrop(const std::shared_ptr<Subscriber>& subscriber) {
  dropped_.fetch_add(1, std::memory_order_relaxed);
  subscriber->dropped->fetch_add(1, std::memory_order_relaxed);
}

void Bus::Post(const std::shared_ptr<Subscriber>& subscriber,
               const std::shared_ptr<const void>& message) {
  bool dropped = false;
  auto run = [subscriber, message] { subscriber->deliver(message); };
  if (burst_messages_ == 0) {
    // The first message of a burst: nothing to batch it with yet, so the
    // consumer is woken now (latency); later ones wait for the burst's end.
    subscriber->mailbox->Post(subscriber->id, std::move(run), subscriber->max_queued, &dropped);
  } else {
    const Mailbox::QuietPost result =
        subscriber->mailbox->PostQuietly(subscriber->id, std::move(run), subscriber->max_queued, &dropped);
    if (result == Mailbox::QuietPost::kQueuedWaiterAsleep &&
        std::find(to_notify_.begin(), to_notify_.end(), subscriber->mailbox) == to_notify_.end()) {
      to_notify_.push_back(subscriber->mailbox);
    }
  }
  if (dropped) CountDrop(subscriber);
}

uint64_t Bus::dropped(SubscriptionId id) const {
  std::lock_guard lock(mutex_);
  const auto it = drop_counters_.find(id);
  return it == drop_counters_.end() ? 0 : it->second->load();
}

}  // namespace omniform::agents

// The C API, not lcm::LCM::subscribeFunction: its wrapper reads the receive
// buffer before our code runs, i.e. before the acquire above.
extern "C" void OmniformBusOnMessage(const lcm_recv_buf_t* buffer, const char* channel, void* entry) {
  auto* channel_entry = static_cast<omniform::agents::Bus::Channel*>(entry);
  OMNIFORM_TSAN_ACQUIRE(&channel_entry->bus->tsan_sync_);
  channel_entry->bus->Dispatch(buffer, channel, channel_entry);
}

extern "C" void OmniformBusOnClock(const lcm_recv_buf_t* buffer, const char* channel, void* bus) {
  auto* self = static_cast<omniform::agents::Bus*>(bus);
  OMNIFORM_TSAN_ACQUIRE(&self->tsan_sync_);
  self->OnClock(buffer, channel);
}
