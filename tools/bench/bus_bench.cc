// Bus + mailbox against raw lcm::LCM over memq://: throughput and latency
// for the payload sizes of DESIGN.md (a 64 B control message, an 8 KB
// estimate, a 614 KB raw 640x480 YUYV frame).
//
// Both sides do the same work per message: encode on publish, a typed
// decode on receipt, a handler on another thread than the publisher's. The
// peer is what a user of plain LCM writes: lcm.subscribe() with a typed
// handler and a thread calling handle(). Ours adds the guarded decode and
// the hop into the agent's mailbox and thread.
#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "bench/benchmark.h"
#include "omniform/agents/live_object.h"
#include "omniform/messages/messages.h"

namespace omniform::bench {
namespace {

using Steady = std::chrono::steady_clock;
using omniform_msgs::frame_t;

// Messages in flight at most: enough that the publisher rarely waits, few
// enough that memq's queue stays under about 8 MB.
int Window(int bytes) { return std::max(8, std::min(1024, (8 << 20) / bytes)); }

int64_t SteadyMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(Steady::now().time_since_epoch()).count();
}

frame_t Payload(int total_bytes) {
  frame_t frame{};
  frame.width = 640;
  frame.height = 480;
  frame.format = frame_t::FORMAT_YUYV;
  frame.size = 0;
  const int header = frame.getEncodedSize();
  frame.size = std::max(0, total_bytes - header);
  frame.data.assign(static_cast<size_t>(frame.size), 0x80);
  return frame;
}

// What both sides' handlers do with a message.
struct Sink {
  std::atomic<int64_t> received{0};
  std::atomic<int64_t> latency_sum{0};
  std::vector<int64_t> latencies;  // written by the handler thread only, read after
  void Take(const frame_t& frame, bool record_latency) {
    if (record_latency) latencies.push_back(SteadyMicros() - frame.utime);
    received.fetch_add(1, std::memory_order_release);
  }
};

template <typename PublishFn>
double Throughput(PublishFn publish, Sink& sink, frame_t frame, int count) {
  const int window = Window(frame.getEncodedSize());
  const auto start = Steady::now();
  for (int i = 0; i < count; ++i) {
    while (i - sink.received.load(std::memory_order_acquire) >= window) std::this_thread::yield();
    frame.utime = i;
    publish(frame);
  }
  while (sink.received.load(std::memory_order_acquire) < count) std::this_thread::yield();
  return std::chrono::duration<double, std::micro>(Steady::now() - start).count() / count;
}

template <typename PublishFn>
void Latency(PublishFn publish, Sink& sink, frame_t frame, int count) {
  for (int i = 0; i < count; ++i) {
    const int64_t before = sink.received.load(std::memory_order_acquire);
    frame.utime = SteadyMicros();
    publish(frame);
    while (sink.received.load(std::memory_order_acquire) == before) std::this_thread::yield();
  }
}

double Percentile(std::vector<int64_t> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const size_t index = std::min(values.size() - 1, static_cast<size_t>(p * static_cast<double>(values.size())));
  return static_cast<double>(values[index]);
}

// ---- the peer: raw LCM
class RawLcm {
 public:
  explicit RawLcm(bool record_latency) : record_latency_(record_latency) {
    lcm_.subscribe("BENCH", &RawLcm::Handle, this);
    thread_ = std::thread([this] {
      while (running_.load()) lcm_.handleTimeout(20);
    });
  }
  ~RawLcm() {
    running_.store(false);
    thread_.join();
  }
  void Publish(const frame_t& frame) { lcm_.publish("BENCH", &frame); }
  Sink sink;

 private:
  void Handle(const lcm::ReceiveBuffer*, const std::string&, const frame_t* frame) {
    sink.Take(*frame, record_latency_);
  }
  lcm::LCM lcm_{"memq://"};
  bool record_latency_;
  std::atomic<bool> running_{true};
  std::thread thread_;
};

// ---- ours: Bus + LiveObject
class Receiver : public agents::LiveObject {
 public:
  Receiver(agents::Bus& bus, agents::Clock& clock, Sink& sink, bool record_latency)
      : LiveObject("bench_receiver", bus, clock) {
    Subscribe<frame_t>("BENCH", [&sink, record_latency](const frame_t& f) { sink.Take(f, record_latency); });
  }
  ~Receiver() override { Stop(); }
};

class Ours {
 public:
  explicit Ours(bool record_latency) : receiver_(bus_, clock_, sink, record_latency) {
    bus_.Start();
    receiver_.Start();
  }
  ~Ours() {
    receiver_.Stop();
    bus_.Stop();
  }
  void Publish(const frame_t& frame) { bus_.Publish("BENCH", frame); }
  Sink sink;

 private:
  agents::Bus bus_{"memq://"};
  agents::WallClock clock_;
  Receiver receiver_;
};

std::vector<Result> BusBenchmarks() {
  std::vector<Result> results;
  const struct {
    const char* label;
    int bytes;
    int count;
  } sizes[] = {{"64B", 64, 100000}, {"8KB", 8192, 40000}, {"614KB", 614400, 1500}};
  for (const auto& size : sizes) {
    const frame_t frame = Payload(size.bytes);
    double ours = 0, peer = 0;
    // Alternate and keep the best of five, so that neither side pays for
    // the other's warm-up or for a noisy neighbour (large frames especially:
    // their cost is mostly page faults, which vary from run to run).
    for (int round = 0; round < 5; ++round) {
      {
        RawLcm raw(false);
        const double t = Throughput([&](const frame_t& f) { raw.Publish(f); }, raw.sink, frame, size.count);
        peer = round == 0 ? t : std::min(peer, t);
      }
      {
        Ours bus(false);
        const double t = Throughput([&](const frame_t& f) { bus.Publish(f); }, bus.sink, frame, size.count);
        ours = round == 0 ? t : std::min(ours, t);
      }
    }
    results.push_back({std::string("bus_throughput_") + size.label, ours, peer,
                       "raw lcm::LCM memq:// typed subscribe + handle() thread", "us per message"});
  }
  {
    const frame_t frame = Payload(64);
    constexpr int kSamples = 20000;
    RawLcm raw(true);
    Latency([&](const frame_t& f) { raw.Publish(f); }, raw.sink, frame, kSamples);
    Ours bus(true);
    Latency([&](const frame_t& f) { bus.Publish(f); }, bus.sink, frame, kSamples);
    const char* peer = "raw lcm::LCM memq:// publish to handler";
    results.push_back({"bus_latency_p50_64B", Percentile(bus.sink.latencies, 0.5),
                       Percentile(raw.sink.latencies, 0.5), peer, "us, publish to handler, median"});
    results.push_back({"bus_latency_p99_64B", Percentile(bus.sink.latencies, 0.99),
                       Percentile(raw.sink.latencies, 0.99), peer, "us, publish to handler, 99th percentile"});
  }
  return results;
}

const Registrar kRegistrar("bus", BusBenchmarks);

}  // namespace
}  // namespace omniform::bench
