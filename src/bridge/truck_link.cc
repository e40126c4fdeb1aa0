#include "omniform/bridge/truck_link.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace omniform::bridge {
namespace {

std::string Seconds(int64_t us) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f s", static_cast<double>(us) * 1e-6);
  return text;
}

}  // namespace

Reporter ReporterOrStderr(Reporter report) {
  if (report) return report;
  return [](const std::string& line) { std::fprintf(stderr, "formation_bridge: %s\n", line.c_str()); };
}

std::string BridgeHeartbeatChannel(int robot) { return messages::RobotChannel(robot, "BRIDGE_HEARTBEAT"); }

TruckLink::TruckLink(agents::Bus& bus, agents::Clock& wall_clock, const TruckLinkParams& params,
                     const DriveCalibration& calibration, Reporter report)
    : LiveObject("truck_link_R" + std::to_string(params.robot), bus, wall_clock),
      params_(params),
      calibration_(calibration),
      report_(ReporterOrStderr(std::move(report))),
      port_(params.serial.device, params.serial.baud),
      watchdog_(std::llround(params.watchdog_timeout * 1e6)),
      command_channel_(messages::RobotChannel(params.robot, messages::kCommand)),
      heartbeat_channel_(BridgeHeartbeatChannel(params.robot)),
      current_(calibration.Neutral()) {
  if (params.poll_period_us <= 0) throw std::invalid_argument("TruckLink: poll period must be > 0");
  Subscribe<omniform_msgs::command_t>(command_channel_,
                                      [this](const omniform_msgs::command_t& c) { OnCommand(c); });
  AddTimer(params.poll_period_us, [this] { Poll(); });
  AddTimer(params.heartbeat_period_us, [this] { Beat(omniform_msgs::heartbeat_t::STATE_RUNNING); });
}

TruckLink::~TruckLink() { Stop(); }

TruckLinkStats TruckLink::stats() const {
  std::lock_guard lock(stats_mutex_);
  return stats_;
}

void TruckLink::OnStart() {
  Beat(omniform_msgs::heartbeat_t::STATE_STARTING);
  TryOpen();
}

void TruckLink::OnStop() {
  // The last words: stop, because the bridge is going.
  if (port_.is_open()) SendCurrent(kFlagStop | kFlagShutdown);
  port_.Close();
  Beat(omniform_msgs::heartbeat_t::STATE_STOPPING);
}

void TruckLink::OnCommand(const omniform_msgs::command_t& command) {
  if (command.robot != params_.robot) {
    std::lock_guard lock(stats_mutex_);
    ++stats_.ignored_commands;
    return;
  }
  if (watchdog_.Feed(NowMicros()) == CommandWatchdog::Event::kResumed) {
    report_(command_channel_ + ": fresh commands again, driving");
  }
  current_ = calibration_.Map(command.v, command.omega);
  {
    std::lock_guard lock(stats_mutex_);
    ++stats_.commands;
    if (current_.saturated()) ++stats_.saturated_commands;
    stats_.last_drive = current_;
  }
  if (port_.is_open()) SendCurrent();
}

void TruckLink::Poll() {
  const int64_t now = NowMicros();
  if (!port_.is_open() && now >= next_open_us_) TryOpen();
  if (port_.is_open()) ReadTruck();
  if (watchdog_.Check(now) == CommandWatchdog::Event::kExpired) {
    {
      std::lock_guard lock(stats_mutex_);
      stats_.watchdog_stops = watchdog_.expirations();
    }
    report_("no fresh command on " + command_channel_ + " for " + Seconds(watchdog_.timeout_us()) +
            ": stopping the truck (watchdog stop " + std::to_string(watchdog_.expirations()) + ")");
    if (port_.is_open()) SendCurrent();
  }
  const int64_t resend_us = std::llround(params_.serial.resend_period * 1e6);
  if (port_.is_open() && now - last_sent_us_ >= resend_us) SendCurrent();
}

void TruckLink::TryOpen() {
  const int64_t now = NowMicros();
  std::string error;
  if (!port_.Open(&error)) {
    next_open_us_ = now + std::llround(params_.serial.reconnect_period * 1e6);
    if (lost_at_us_ < 0) {
      lost_at_us_ = now;
      report_("serial " + error + "; the truck is not being driven, retrying every " +
              Seconds(std::llround(params_.serial.reconnect_period * 1e6)));
    }
    return;
  }
  decoder_.Reset();  // half a frame from before the outage will never be completed
  {
    std::lock_guard lock(stats_mutex_);
    stats_.connected = true;
    if (ever_connected_) ++stats_.reconnects;
  }
  if (ever_connected_ || lost_at_us_ >= 0) {
    report_("serial " + port_.path() + ": " + (ever_connected_ ? "reconnected" : "opened") + " after " +
            Seconds(now - (lost_at_us_ >= 0 ? lost_at_us_ : now)));
  }
  ever_connected_ = true;
  lost_at_us_ = -1;
  SendCurrent();  // the truck learns the current state (stop while waiting or expired) at once
}

void TruckLink::ReadTruck() {
  for (;;) {
    size_t got = 0;
    std::string error;
    const SerialStatus status = port_.Read(read_buffer_.data(), read_buffer_.size(), &got, &error);
    if (status == SerialStatus::kWouldBlock) return;
    if (status != SerialStatus::kOk) {
      HandleLoss(error);
      return;
    }
    decoded_.clear();
    decoder_.Feed(read_buffer_.data(), got, &decoded_);
    std::lock_guard lock(stats_mutex_);
    for (const DecodedFrame& frame : decoded_) {
      if (frame.kind != FrameKind::kStatus) continue;  // a command echoed back: well formed, not ours to act on
      ++stats_.status_frames;
      stats_.last_status = frame.status;
    }
    stats_.decoder = decoder_.counters();
  }
}

void TruckLink::SendCurrent(uint8_t extra_flags) {
  CommandFrame frame;
  frame.seq = seq_;
  const bool stop = watchdog_.stopped() || (extra_flags & kFlagStop) != 0;
  if (stop) {
    const DriveCommand neutral = calibration_.Neutral();
    frame.throttle = neutral.throttle;
    frame.steering = neutral.steering;
    frame.flags = kFlagStop;
    if (watchdog_.state() == CommandWatchdog::State::kExpired) frame.flags |= kFlagWatchdog;
  } else {
    frame.throttle = current_.throttle;
    frame.steering = current_.steering;
    if (current_.saturated()) frame.flags |= kFlagSaturated;
  }
  frame.flags |= extra_flags;
  const FrameBytes bytes = EncodeCommandFrame(frame);
  std::string error;
  // The send time is taken before the write: once the frame is out, the
  // clock may move on (a simulated clock advanced by whoever saw the frame
  // arrive), and a time read after it would postpone the next resend.
  last_sent_us_ = NowMicros();
  const SerialStatus status = port_.Write(bytes.data(), bytes.size(), &error);
  if (status == SerialStatus::kOk) {
    ++seq_;
    std::lock_guard lock(stats_mutex_);
    ++stats_.frames_sent;
    if (stop) ++stats_.stop_frames_sent;
    return;
  }
  if (status == SerialStatus::kWouldBlock) {
    std::lock_guard lock(stats_mutex_);
    ++stats_.write_stalls;
    return;
  }
  HandleLoss(error);
}

void TruckLink::HandleLoss(const std::string& error) {
  port_.Close();
  const int64_t now = NowMicros();
  lost_at_us_ = now;
  next_open_us_ = now + std::llround(params_.serial.reconnect_period * 1e6);
  {
    std::lock_guard lock(stats_mutex_);
    ++stats_.disconnects;
    stats_.connected = false;
  }
  report_("serial " + error + ": the device vanished; the truck is not being driven, reopening every " +
          Seconds(std::llround(params_.serial.reconnect_period * 1e6)));
}

void TruckLink::Beat(int8_t state) {
  omniform_msgs::heartbeat_t beat{};
  beat.utime = NowMicros();
  beat.robot = params_.robot;
  beat.seq = heartbeat_seq_++;
  beat.process = "formation_bridge";
  beat.state = state;
  Publish(heartbeat_channel_, beat);
}

}  // namespace omniform::bridge
