// Helpers for the estimator agents' wiring tests over memq://: a collector of
// published messages, a simulated run clock driven by SIM.CLOCK (as the
// simulator drives it), and the exact planar kinematics that generate the
// synthetic detections.
#pragma once

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "omniform/agents/bus.h"
#include "omniform/agents/clock.h"
#include "omniform/agents/mailbox.h"
#include "omniform/estimators/angles.h"
#include "omniform/messages/messages.h"

#include "agents/test_util.h"

namespace omniform::estimators::testing {

/// Receives every `Message` on `channel` on a thread of its own and keeps them.
template <typename Message>
class Collector {
 public:
  Collector(agents::Bus& bus, const std::string& channel) : thread_([this] { Drain(); }) {
    bus.Subscribe<Message>(channel, mailbox_, [this](const Message& m) {
      std::lock_guard lock(mutex_);
      messages_.push_back(m);
      changed_.notify_all();
    });
  }
  ~Collector() {
    mailbox_->Close();
    thread_.join();
  }

  /// Waits (up to 30 s of wall time, generous for sanitizer builds) until
  /// `done(messages)` holds; false on time-out. Not a timing assertion: a
  /// time-out means the message never came.
  bool WaitUntil(const std::function<bool(const std::vector<Message>&)>& done) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, std::chrono::seconds(30), [&] { return done(messages_); });
  }
  bool WaitForCount(size_t count) {
    return WaitUntil([count](const std::vector<Message>& all) { return all.size() >= count; });
  }
  std::vector<Message> Messages() {
    std::lock_guard lock(mutex_);
    return messages_;
  }
  size_t Count() {
    std::lock_guard lock(mutex_);
    return messages_.size();
  }

 private:
  void Drain() {
    agents::Mailbox::Item item;
    while (mailbox_->Wait(&item, std::nullopt) != agents::Mailbox::WaitResult::kClosed) {
      if (item.run) item.run();
      item.run = nullptr;
    }
  }

  std::shared_ptr<agents::Mailbox> mailbox_ = std::make_shared<agents::Mailbox>();
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Message> messages_;
  std::thread thread_;
};

using ::omniform::testing::PublishClock;  // agents/test_util.h

/// Polls `done` every millisecond for up to 30 s of wall time.
inline bool WaitFor(const std::function<bool()>& done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

// ---- exact planar kinematics (eq. 1)

struct Pose {
  double x = 0, y = 0, theta = 0;
};

/// Eq. 1 integrated exactly for velocities held over dt.
inline Pose ExactStep(const Pose& p, double v, double omega, double dt) {
  Pose next;
  if (std::abs(omega) < 1e-12) {
    next.x = p.x + v * dt * std::cos(p.theta);
    next.y = p.y + v * dt * std::sin(p.theta);
  } else {
    next.x = p.x + v / omega * (std::sin(p.theta + omega * dt) - std::sin(p.theta));
    next.y = p.y - v / omega * (std::cos(p.theta + omega * dt) - std::cos(p.theta));
  }
  next.theta = WrapAngle(p.theta + omega * dt);
  return next;
}

/// Range [m] and bearing [rad, observer's body frame] of `target` seen from `observer`.
inline void RangeBearingOf(const Pose& observer, const Pose& target, double* range, double* bearing) {
  *range = std::hypot(target.x - observer.x, target.y - observer.y);
  *bearing = WrapAngle(std::atan2(target.y - observer.y, target.x - observer.x) - observer.theta);
}

/// A follower law with feed-forward (the same as leader_ekf_test.cc): the
/// follower's point d = 0.1 m ahead tracks the point `behind` m behind the
/// leader; returns (v, ω).
inline std::pair<double, double> FollowerLaw(const Pose& leader, double v_i, double omega_i, const Pose& follower,
                                             double behind = 0.5) {
  const double d = 0.1, gain = 1.0;
  const double target_x = leader.x - behind * std::cos(leader.theta);
  const double target_y = leader.y - behind * std::sin(leader.theta);
  const double target_vx = v_i * std::cos(leader.theta) + behind * omega_i * std::sin(leader.theta);
  const double target_vy = v_i * std::sin(leader.theta) - behind * omega_i * std::cos(leader.theta);
  const double point_x = follower.x + d * std::cos(follower.theta);
  const double point_y = follower.y + d * std::sin(follower.theta);
  const double vx = target_vx + gain * (target_x - point_x), vy = target_vy + gain * (target_y - point_y);
  const double c = std::cos(follower.theta), s = std::sin(follower.theta);
  return {c * vx + s * vy, (-s * vx + c * vy) / d};
}

inline omniform_msgs::detection_t Detection(int teammate, double range, double bearing, double range_sigma,
                                            double bearing_sigma, float quality = 0.9f) {
  omniform_msgs::detection_t d{};
  d.teammate = teammate;
  d.color = static_cast<int8_t>(teammate - 1);
  d.range = range;
  d.bearing = bearing;
  d.range_sigma = range_sigma;
  d.bearing_sigma = bearing_sigma;
  d.area = 200;
  d.quality = quality;
  return d;
}

inline omniform_msgs::detections_t Frame(int robot, int64_t tick, int64_t utime,
                                         const std::vector<omniform_msgs::detection_t>& detections,
                                         bool rejected = false) {
  omniform_msgs::detections_t frame{};
  frame.utime = utime;
  frame.robot = robot;
  frame.tick = tick;
  frame.frame_rejected = rejected;
  frame.detections = detections;
  frame.num_detections = static_cast<int16_t>(detections.size());
  return frame;
}

/// The encoding of `message`; LCM's layout puts the 8-byte type hash first.
template <typename Message>
std::vector<uint8_t> Encode(const Message& message) {
  std::vector<uint8_t> bytes(static_cast<size_t>(message.getEncodedSize()));
  message.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

}  // namespace omniform::estimators::testing
