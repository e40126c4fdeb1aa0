#include "omniform/agents/log_recorder.h"

#include <chrono>
#include <cstdio>
#include <future>
#include <thread>

namespace omniform::agents {

LogRecorder::LogRecorder(Bus& bus, Clock& clock, const std::string& path, const std::string& channels)
    : LiveObject("log_recorder", bus, clock), path_(path) {
  log_ = std::make_unique<lcm::LogFile>(path, "w");
  if (!log_->good()) throw BusError("cannot open log file '" + path + "' for writing");
  subscription_ = SubscribeRaw(channels, [this](const RawMessage& m) { Write(m); }, SubscribeOptions{kMaxQueued});
  AddTimer(1000000, [this] {
    if (log_) std::fflush(log_->getFilePtr());
  });
}

LogRecorder::~LogRecorder() { Stop(); }

uint64_t LogRecorder::dropped() const { return bus().dropped(subscription_); }

void LogRecorder::Write(const RawMessage& message) {
  lcm::LogEvent event{};
  event.eventnum = static_cast<int64_t>(written_.load());
  // Non-decreasing (the header says why a later message can carry an
  // earlier time).
  if (written_.load() == 0 || message.run_utime > last_timestamp_) last_timestamp_ = message.run_utime;
  event.timestamp = last_timestamp_;
  event.channel = message.channel;
  event.datalen = static_cast<int32_t>(message.bytes->size());
  event.data = const_cast<uint8_t*>(message.bytes->data());
  if (log_->writeEvent(&event) != 0) {
    write_errors_.fetch_add(1);
    return;
  }
  written_.fetch_add(1);
}

bool LogRecorder::Drain(double timeout_s) {
  if (!running()) return false;  // not started, or stopped: nothing would take the marker
  // Through LCM, what is already published may still be with the dispatch
  // thread; in-process, it is in the mailbox when Publish returns.
  if (!bus().direct()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  auto written = std::make_shared<std::promise<void>>();
  std::future<void> done = written->get_future();
  Post([written] { written->set_value(); });  // behind everything queued so far
  return done.wait_for(std::chrono::duration<double>(timeout_s)) == std::future_status::ready;
}

void LogRecorder::OnStop() {
  log_.reset();  // flushes and closes
}

}  // namespace omniform::agents
