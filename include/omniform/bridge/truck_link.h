#pragma once
// TruckLink: the command side of formation_bridge — R<i>.CMD to the truck's
// radio over a serial port (truck_protocol.h), with the stop watchdog and
// the reconnect. A thin live object over DriveCalibration, CommandWatchdog,
// TruckFrameDecoder and SerialPort.
//
// @system TruckLink
// @input  R<robot>.CMD (command_t): (v, ω) of the controllers
// @output serial: one command frame per fresh command, the current frame
//         again every resend period, a stop frame when the watchdog fires and
//         a shutdown stop frame from Stop()
// @output R<robot>.BRIDGE_HEARTBEAT (heartbeat_t, process "formation_bridge"),
//         every 0.5 s of wall time — not R<robot>.HEARTBEAT, which is the
//         node's: a live bridge must not hide a dead node from its teammates
// @endsystem
//
// Time is the wall clock it is given (hardware runs in real time): a command
// is fresh when it arrives, whatever its utime says (the node's clock may be
// another host's). No fresh command for watchdog_timeout (0.25 s) ⇒ a stop
// frame (throttle 0, steering at trim, kFlagStop | kFlagWatchdog) within one
// poll period (5 ms) of the deadline, one line through the reporter, a count;
// the next fresh command drives again and says so. Until the first command
// the truck is held stopped, without a report.
// The serial device failing (write or read: EIO, hang-up, unplugged) is
// reported once, the port closed and reopened every reconnect_period until it
// opens again (reported with the outage's length); meanwhile commands keep
// feeding the watchdog, so the frame sent on reconnect is the current one.
// Bytes from the truck are decoded; malformed ones are counted and skipped.

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "omniform/agents/live_object.h"
#include "omniform/bridge/command_watchdog.h"
#include "omniform/bridge/drive_calibration.h"
#include "omniform/bridge/reporter.h"
#include "omniform/bridge/serial_port.h"
#include "omniform/bridge/truck_protocol.h"
#include "omniform/config/bridge_config.h"
#include "omniform/messages/messages.h"

namespace omniform::bridge {

/// "R<robot>.BRIDGE_HEARTBEAT".
std::string BridgeHeartbeatChannel(int robot);

struct TruckLinkParams {
  int robot = 1;
  config::SerialLinkConfig serial;
  double watchdog_timeout = 0.25;  ///< [s]
  int64_t poll_period_us = 5000;   ///< how often the watchdog, the reader and the reconnect look
  int64_t heartbeat_period_us = 500000;
};

/// What a TruckLink did so far (a copy; see TruckLink::stats()).
struct TruckLinkStats {
  uint64_t commands = 0;          ///< fresh commands taken from R<i>.CMD
  uint64_t ignored_commands = 0;  ///< on the channel but for another robot
  uint64_t saturated_commands = 0;
  uint64_t frames_sent = 0;       ///< every frame written, stops included
  uint64_t stop_frames_sent = 0;
  uint64_t watchdog_stops = 0;    ///< times the watchdog fired
  uint64_t write_stalls = 0;      ///< writes given up because the device was not reading
  uint64_t disconnects = 0;       ///< the device failed while open
  uint64_t reconnects = 0;        ///< opens after a disconnect
  bool connected = false;
  uint64_t status_frames = 0;     ///< well-formed status frames from the truck
  DecoderCounters decoder;        ///< malformed input from the truck
  StatusFrame last_status;        ///< the newest status frame (when status_frames > 0)
  DriveCommand last_drive;        ///< what the last fresh command mapped to
};

class TruckLink final : public agents::LiveObject {
 public:
  /// Throws std::invalid_argument for a bad baud rate or timeout. The port is
  /// opened in Start() (a device absent then is retried like a vanished one).
  TruckLink(agents::Bus& bus, agents::Clock& wall_clock, const TruckLinkParams& params,
            const DriveCalibration& calibration, Reporter report = {});
  ~TruckLink() override;

  TruckLinkStats stats() const;

 private:
  void OnStart() override;
  void OnStop() override;
  void OnCommand(const omniform_msgs::command_t& command);
  void Poll();
  void TryOpen();
  void ReadTruck();
  void SendCurrent(uint8_t extra_flags = 0);
  void HandleLoss(const std::string& error);
  void Beat(int8_t state);

  TruckLinkParams params_;
  DriveCalibration calibration_;
  Reporter report_;
  SerialPort port_;
  CommandWatchdog watchdog_;
  TruckFrameDecoder decoder_;
  std::string command_channel_;
  std::string heartbeat_channel_;
  DriveCommand current_;           // the last fresh command, mapped
  uint8_t seq_ = 0;
  int64_t last_sent_us_ = 0;
  int64_t next_open_us_ = 0;
  int64_t lost_at_us_ = -1;        // start of the current outage, -1: none
  bool ever_connected_ = false;
  int64_t heartbeat_seq_ = 0;
  std::vector<uint8_t> read_buffer_ = std::vector<uint8_t>(256);
  std::vector<DecodedFrame> decoded_;

  mutable std::mutex stats_mutex_;
  TruckLinkStats stats_;
};

}  // namespace omniform::bridge
