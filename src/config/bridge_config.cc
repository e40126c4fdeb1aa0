#include "omniform/config/bridge_config.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace omniform::config {
namespace {

SerialLinkConfig ReadSerialLinkConfig(const ConfigNode& n) {
  SerialLinkConfig c;
  c.device = n.String("device", c.device);
  if (c.device.empty()) n.Fail("device", "expected a serial device path, got an empty string");
  if (n.Has("baud")) {
    c.baud = n.Int("baud", c.baud, Range::Positive());
    const std::vector<int>& rates = SupportedBaudRates();
    if (std::find(rates.begin(), rates.end(), c.baud) == rates.end()) {
      std::string spelled;
      for (int rate : rates) spelled += (spelled.empty() ? "" : ", ") + std::to_string(rate);
      n.Fail("baud", "expected a standard baud rate (" + spelled + "), got " + std::to_string(c.baud));
    }
  }
  c.reconnect_period = n.Double("reconnect_period_s", c.reconnect_period, Range::OpenClosed(0, 60));
  c.resend_period = n.Double("resend_period_s", c.resend_period, Range::OpenClosed(0, 1));
  return c;
}

VideoSourceConfig ReadVideoSourceConfig(const ConfigNode& n) {
  VideoSourceConfig c;
  c.source = n.String("source", c.source);
  if (c.source.empty()) n.Fail("source", "expected a device, an index or a video file, got an empty string");
  c.frame_rate = n.Double("frame_rate_hz", c.frame_rate, Range::Closed(0, 1000));
  c.size_mismatch = n.Enum("size_mismatch", c.size_mismatch, FrameSizePolicyNames());
  c.loop = n.Bool("loop", c.loop);
  c.jpeg_quality = n.Int("jpeg_quality", c.jpeg_quality, Range::Closed(1, 100));
  return c;
}

DriveCalibrationConfig ReadDriveCalibrationConfig(const ConfigNode& n) {
  DriveCalibrationConfig c;
  c.throttle_per_mps = n.Double("throttle_per_mps", c.throttle_per_mps, Range::Positive());
  c.throttle_dead_band = n.Int("throttle_dead_band", c.throttle_dead_band, Range::Closed(0, 126));
  c.min_speed = n.Double("min_speed_mps", c.min_speed, Range::NonNegative());
  c.max_forward_throttle = n.Int("max_forward_throttle", c.max_forward_throttle, Range::Closed(1, 127));
  c.max_reverse_throttle = n.Int("max_reverse_throttle", c.max_reverse_throttle, Range::Closed(0, 127));
  // 0 stands for "the truck's max_steering_angle"; otherwise a real lock angle.
  c.full_scale_steering_angle =
      n.Angle("full_scale_steering_deg", c.full_scale_steering_angle, Range::Closed(0, 89));
  c.max_steering_command = n.Int("max_steering_command", c.max_steering_command, Range::Closed(1, 127));
  c.steering_trim = n.Int("steering_trim", c.steering_trim, Range::Closed(-64, 64));
  c.invert_steering = n.Bool("invert_steering", c.invert_steering);
  if (c.throttle_dead_band >= c.max_forward_throttle) {
    n.Fail("throttle_dead_band", "expected less than max_forward_throttle (" +
                                     std::to_string(c.max_forward_throttle) + "), got " +
                                     std::to_string(c.throttle_dead_band));
  }
  return c;
}

}  // namespace

const std::vector<int>& SupportedBaudRates() {
  static const std::vector<int> kRates = {1200,   2400,   4800,   9600,   19200,  38400,  57600,
                                          115200, 230400, 460800, 500000, 921600, 1000000};
  return kRates;
}

const EnumNames<FrameSizePolicy>& FrameSizePolicyNames() {
  static const EnumNames<FrameSizePolicy> kNames = {{"refuse", FrameSizePolicy::kRefuse},
                                                    {"resize", FrameSizePolicy::kResize}};
  return kNames;
}

BridgeConfig ReadBridgeConfig(const ConfigNode& n) {
  BridgeConfig c;
  c.watchdog_timeout = n.Double("watchdog_s", c.watchdog_timeout, Range::OpenClosed(0, 5));
  c.serial = ReadSerialLinkConfig(n.Map("serial"));
  c.video = ReadVideoSourceConfig(n.Map("video"));
  c.drive = ReadDriveCalibrationConfig(n.Map("drive"));
  return c;
}

}  // namespace omniform::config
