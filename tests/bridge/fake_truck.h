// A fake truck on a pseudo-terminal, for the bridge tests: the test holds the
// master side, the bridge opens the slave through a symlink (as it would a
// udev /dev/serial/by-id link), so that the "device" can vanish (the master
// closed) and come back (a new pty, the symlink re-pointed) under one path.
// A reader thread decodes every frame the bridge sends and stamps it with
// the steady clock on arrival.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "omniform/bridge/truck_protocol.h"

namespace omniform::bridge::testing {

struct ReceivedFrame {
  CommandFrame command;
  std::chrono::steady_clock::time_point arrived;
};

class FakeTruck {
 public:
  FakeTruck() {
    char pattern[] = "/tmp/omniform_bridge_test_XXXXXX";
    if (::mkdtemp(pattern) == nullptr) throw std::runtime_error("mkdtemp failed");
    directory_ = pattern;
    link_path_ = directory_ + "/truck";
    Connect();
  }
  ~FakeTruck() {
    Disconnect();
    std::error_code ignored;
    std::filesystem::remove_all(directory_, ignored);
  }

  /// The path the bridge opens.
  const std::string& path() const { return link_path_; }

  /// A new pty, the symlink pointing at its slave; the reader starts.
  void Connect() {
    int slave = -1;
    if (::openpty(&master_, &slave, nullptr, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
    const std::string slave_name = ::ttyname(slave);
    ::close(slave);  // the bridge opens it by name
    ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
    const std::string temporary = link_path_ + ".new";
    std::filesystem::remove(temporary);
    std::filesystem::create_symlink(slave_name, temporary);
    std::filesystem::rename(temporary, link_path_);  // atomic: the bridge never sees no link mid-swap
    running_ = true;
    reader_ = std::thread([this] { Read(); });
  }

  /// The device vanishes: the master is closed (the slave hangs up).
  void Disconnect() {
    running_ = false;
    if (reader_.joinable()) reader_.join();
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }

  /// Bytes from the truck to the bridge.
  void Send(const std::vector<uint8_t>& bytes) {
    size_t written = 0;
    while (written < bytes.size()) {
      const ssize_t n = ::write(master_, bytes.data() + written, bytes.size() - written);
      if (n > 0) written += static_cast<size_t>(n);
    }
  }

  std::vector<ReceivedFrame> frames() const {
    std::lock_guard lock(mutex_);
    return frames_;
  }
  size_t frame_count() const {
    std::lock_guard lock(mutex_);
    return frames_.size();
  }
  DecoderCounters counters() const {
    std::lock_guard lock(mutex_);
    return decoder_.counters();
  }

 private:
  void Read() {
    std::vector<uint8_t> buffer(256);
    std::vector<DecodedFrame> decoded;
    while (running_) {
      pollfd p{master_, POLLIN, 0};
      if (::poll(&p, 1, 2) <= 0 || (p.revents & POLLIN) == 0) {
        // POLLHUP while no one has the slave open: wait without spinning.
        if ((p.revents & POLLHUP) != 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      const ssize_t n = ::read(master_, buffer.data(), buffer.size());
      if (n <= 0) continue;
      const auto now = std::chrono::steady_clock::now();
      std::lock_guard lock(mutex_);
      decoded.clear();
      decoder_.Feed(buffer.data(), static_cast<size_t>(n), &decoded);
      for (const DecodedFrame& frame : decoded) {
        if (frame.kind == FrameKind::kCommand) frames_.push_back({frame.command, now});
      }
    }
  }

  std::string directory_;
  std::string link_path_;
  int master_ = -1;
  std::atomic<bool> running_{false};
  std::thread reader_;
  mutable std::mutex mutex_;
  TruckFrameDecoder decoder_;
  std::vector<ReceivedFrame> frames_;
};

}  // namespace omniform::bridge::testing
