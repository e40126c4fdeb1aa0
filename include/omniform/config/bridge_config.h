#pragma once
// The `bridge` section: how formation_bridge drives one real truck (docs/DESIGN.md
// "Processes and data flow") — the serial link to the radio, the camera, the command watchdog
// and the calibration that turns (v, ω) into throttle and steering.
// Plain values; omniform/bridge/ has the cores that use them
// (drive_calibration.h, command_watchdog.h, serial_port.h, truck_link.h,
// camera_publisher.h). The section is optional: without it every value is
// its default, and formation_bridge runs on the defaults and its command line.
// Units: metres, seconds, radians (the YAML spells the unit in each key;
// angles there are in degrees); throttle and steering are the radio's
// command units, −127..127 (truck_protocol.h). Keys: configs/README.md.

#include <string>
#include <vector>

#include "omniform/config/config_node.h"

namespace omniform::config {

/// The baud rates a serial link may use (termios' standard speeds).
const std::vector<int>& SupportedBaudRates();

/// The serial port the radio (or the truck's microcontroller) sits on.
struct SerialLinkConfig {
  std::string device = "/dev/ttyUSB0";  ///< path; a stable udev symlink is best (/dev/serial/by-id/…)
  int baud = 115200;                    ///< one of SupportedBaudRates()
  double reconnect_period = 1.0;        ///< [s] a vanished device is reopened this often
  double resend_period = 0.1;           ///< [s] the current frame is repeated at least this often
};

/// What to do with a camera frame that is not the robot's configured size.
enum class FrameSizePolicy {
  kRefuse,  ///< drop it, count it, say so once (the calibration is for the configured size)
  kResize,  ///< scale it to the configured size (right only if the calibration was made at that size)
};
const EnumNames<FrameSizePolicy>& FrameSizePolicyNames();

/// The camera: a V4L2 device, its index, or a video file (cv::VideoCapture).
struct VideoSourceConfig {
  std::string source = "/dev/video0";  ///< "/dev/video0", "0" (an index) or a file name
  double frame_rate = 0.0;             ///< [Hz] 0: the source's own (a file's FPS; the camera's rate)
  FrameSizePolicy size_mismatch = FrameSizePolicy::kRefuse;
  bool loop = false;                   ///< a video file starts again at its end (else the bridge stops)
  int jpeg_quality = 90;               ///< 1..100, for frames sent JPEG-encoded over udpm://
};

/// (v, ω) → radio commands. Throttle: |t| = dead_band + throttle_per_mps·|v|
/// (the truck does not move below the dead band), neutral below min_speed.
/// Steering: the bicycle model ω = v·tan φ / L (L the truck's wheelbase) gives
/// φ, clipped to the truck's max_steering_angle; the command is
/// trim + φ / full_scale_steering_angle · max_steering_command.
struct DriveCalibrationConfig {
  double throttle_per_mps = 100.0;      ///< command units per m/s above the dead band, > 0
  int throttle_dead_band = 10;          ///< command units, 0..126
  double min_speed = 0.02;              ///< [m/s] |v| below it: neutral throttle, centred steering
  int max_forward_throttle = 127;       ///< 1..127
  int max_reverse_throttle = 127;       ///< 0..127; 0 forbids reversing
  double full_scale_steering_angle = 0; ///< [rad] φ at max_steering_command; 0: the truck's max_steering_angle
  int max_steering_command = 127;       ///< 1..127
  int steering_trim = 0;                ///< command units added to every steering command (centres the servo)
  bool invert_steering = false;         ///< true: positive commands steer right
};

struct BridgeConfig {
  double watchdog_timeout = 0.25;   ///< [s] no fresh command this long ⇒ stop
  SerialLinkConfig serial;
  VideoSourceConfig video;
  DriveCalibrationConfig drive;
};

/// Reads the `bridge` map (absent: all defaults). Throws
/// ConfigError for an unknown, mistyped or out-of-range key (e.g. a baud
/// rate that is not a standard speed).
BridgeConfig ReadBridgeConfig(const ConfigNode& node);

}  // namespace omniform::config
