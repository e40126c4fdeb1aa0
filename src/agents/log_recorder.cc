#include "omniform/agents/log_recorder.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <regex>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "omniform/messages/guarded_decode.h"
#include "omniform/messages/messages.h"

namespace omniform::agents {

namespace {

bool IsFrameChannel(const std::string& channel) {
  static const std::regex kFrameChannel("R[0-9]+\\.IMAGE");
  return std::regex_match(channel, kFrameChannel);
}

/// The frame_t `raw` with its YUYV or BGR pixels JPEG-encoded at `quality`;
/// null when it is to be written as received (see the header). Runs on an
/// encoding task: touches nothing but its arguments.
std::shared_ptr<const std::vector<uint8_t>> EncodeFrameAsJpeg(std::shared_ptr<const std::vector<uint8_t>> raw,
                                                              int quality) {
  try {
    omniform_msgs::frame_t frame;
    if (messages::GuardedDecode(raw->data(), raw->size(), &frame) != messages::DecodeStatus::kOk) return nullptr;
    const int width = frame.width;
    const int height = frame.height;
    if (frame.size <= 0 || width <= 0 || height <= 0) return nullptr;
    const size_t pixels = static_cast<size_t>(width) * static_cast<size_t>(height);
    cv::Mat bgr;
    if (frame.format == omniform_msgs::frame_t::FORMAT_YUYV && width % 2 == 0 && frame.data.size() == 2 * pixels) {
      const cv::Mat yuyv(height, width, CV_8UC2, frame.data.data());
      cv::cvtColor(yuyv, bgr, cv::COLOR_YUV2BGR_YUYV);
    } else if (frame.format == omniform_msgs::frame_t::FORMAT_BGR && frame.data.size() == 3 * pixels) {
      bgr = cv::Mat(height, width, CV_8UC3, frame.data.data());
    } else {
      return nullptr;  // already JPEG, or a frame no decoder would take: kept as it came
    }
    std::vector<uint8_t> jpeg;
    if (!cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, quality})) return nullptr;
    frame.data = std::move(jpeg);
    frame.size = static_cast<int32_t>(frame.data.size());
    frame.format = omniform_msgs::frame_t::FORMAT_JPEG;
    const int encoded_size = frame.getEncodedSize();
    auto bytes = std::make_shared<std::vector<uint8_t>>(static_cast<size_t>(encoded_size));
    if (frame.encode(bytes->data(), 0, encoded_size) != encoded_size) return nullptr;
    return bytes;
  } catch (...) {
    // cv::Exception, or out of memory: the frame goes into the log raw.
    return nullptr;
  }
}

}  // namespace

LogRecorder::LogRecorder(Bus& bus, Clock& clock, const std::string& path, const std::string& channels)
    : LogRecorder(bus, clock, path, LogRecorderParams{channels}) {}

LogRecorder::LogRecorder(Bus& bus, Clock& clock, const std::string& path, const LogRecorderParams& params)
    : LiveObject("log_recorder", bus, clock), path_(path), params_(params) {
  if (params.jpeg_quality < 1 || params.jpeg_quality > 100) {
    throw std::invalid_argument("LogRecorder: jpeg_quality must be in [1, 100], got " +
                                std::to_string(params.jpeg_quality));
  }
  if (params.encoder_threads < 1 || params.encoder_threads > 16) {
    throw std::invalid_argument("LogRecorder: encoder_threads must be in [1, 16], got " +
                                std::to_string(params.encoder_threads));
  }
  log_ = std::make_unique<lcm::LogFile>(path, "w");
  if (!log_->good()) throw BusError("cannot open log file '" + path + "' for writing");
  subscription_ = SubscribeRaw(params.channels, [this](const RawMessage& m) { Take(m); }, SubscribeOptions{kMaxQueued});
  AddTimer(1000000, [this] {
    Pump(false);
    if (log_) std::fflush(log_->getFilePtr());
  });
}

LogRecorder::~LogRecorder() { Stop(); }

uint64_t LogRecorder::dropped() const { return bus().dropped(subscription_); }

void LogRecorder::Take(const RawMessage& message) {
  Pending pending;
  pending.message = message;
  if (params_.frames == LogFrames::kJpeg && IsFrameChannel(message.channel)) {
    if (frames_in_hand_ < kMaxFramesInHand) {
      pending.encode = true;
      ++frames_in_hand_;
    } else {
      frames_written_raw_.fetch_add(1);
    }
  }
  pending_.push_back(std::move(pending));
  Pump(false);
  ShareFramesInHand();
}

void LogRecorder::ShareFramesInHand() {
  {
    std::lock_guard lock(room_mutex_);
    frames_in_hand_shared_ = frames_in_hand_;
  }
  room_changed_.notify_all();
}

bool LogRecorder::AwaitEncoderRoom(double timeout_s) {
  if (params_.frames != LogFrames::kJpeg) return true;
  // Messages still in the mailbox count as frames to come: a producer that
  // outpaces this thread would otherwise see room that the frames it already
  // published will take. The mailbox shrinks without a notification when a
  // message other than a frame is handled: the predicate is looked at again
  // every few milliseconds.
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(timeout_s));
  std::unique_lock lock(room_mutex_);
  for (;;) {
    if (frames_in_hand_shared_ + queued() < kMaxFramesInHand / 2) return true;
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) return false;
    room_changed_.wait_until(lock, std::min(deadline, now + std::chrono::milliseconds(5)));
  }
}

void LogRecorder::Pump(bool wait) {
  for (bool progress = true; progress;) {
    progress = false;
    // Encodings start in the order the frames came, so the head is always
    // among the running ones.
    for (Pending& p : pending_) {
      if (running_encoders_ >= params_.encoder_threads) break;
      if (!p.encode || p.job) continue;
      try {
        auto job = std::make_shared<EncodeJob>();
        p.task = std::async(std::launch::async, [this, job, raw = p.message.bytes, quality = params_.jpeg_quality] {
          job->jpeg = EncodeFrameAsJpeg(raw, quality);
          job->done.store(true, std::memory_order_release);
          // Written by the recorder's thread, which may be idle: a producer
          // in AwaitEncoderRoom() waits for it.
          Post([this] { Pump(false); });
        });
        p.job = std::move(job);
        ++running_encoders_;
      } catch (const std::system_error&) {
        // No thread to encode on: written raw.
        p.encode = false;
        --frames_in_hand_;
        frames_written_raw_.fetch_add(1);
      }
    }
    while (!pending_.empty()) {
      Pending& head = pending_.front();
      Bytes bytes = head.message.bytes;
      bool encoded = false;
      if (head.encode) {
        if (!wait && !head.job->done.load(std::memory_order_acquire)) break;
        head.task.get();  // the task's end: at once when `done` is set
        Bytes jpeg = std::move(head.job->jpeg);
        --running_encoders_;
        --frames_in_hand_;
        if (jpeg) {
          bytes = std::move(jpeg);
          encoded = true;
        }
      }
      Write(head.message, bytes);
      if (encoded) frames_encoded_.fetch_add(1);
      const bool freed_an_encoder = head.encode;
      pending_.pop_front();
      progress = true;
      if (freed_an_encoder) {
        ShareFramesInHand();
        break;  // start the next encoding before writing on
      }
    }
  }
}

void LogRecorder::Write(const RawMessage& message, const Bytes& bytes) {
  if (!log_) return;
  lcm::LogEvent event{};
  event.eventnum = static_cast<int64_t>(written_.load());
  // Non-decreasing (the header says why a later message can carry an
  // earlier time).
  if (written_.load() == 0 || message.run_utime > last_timestamp_) last_timestamp_ = message.run_utime;
  event.timestamp = last_timestamp_;
  event.channel = message.channel;
  event.datalen = static_cast<int32_t>(bytes->size());
  event.data = const_cast<uint8_t*>(bytes->data());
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
  // Behind everything queued so far; what the encoders still hold is written first.
  Post([this, written] {
    Pump(true);
    written->set_value();
  });
  return done.wait_for(std::chrono::duration<double>(timeout_s)) == std::future_status::ready;
}

void LogRecorder::OnStop() {
  Pump(true);  // what was taken from the mailbox (a few frames in encoding at most)
  log_.reset();  // flushes and closes
}

}  // namespace omniform::agents
