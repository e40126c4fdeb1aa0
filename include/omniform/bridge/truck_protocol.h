#pragma once
// The serial protocol between formation_bridge (the host) and the truck's
// radio interface (a microcontroller that turns it into the RC transmitter's
// PPM, or the truck's own controller). Pure: bytes in, bytes out, no I/O.
//
// Every frame is 7 bytes, both directions:
//
//   byte  0      1      2      3         4         5       6
//         0xA5   type   seq    payload0  payload1  flags   CRC-8
//
//   start  0xA5 (kStartByte).
//   type   0x01 host → truck command (kCommandFrame),
//          0x81 truck → host status  (kStatusFrame).
//   seq    uint8, +1 per command frame sent (wraps 255 → 0); a status frame
//          echoes the seq of the last command frame the truck accepted.
//   command:  payload0 = throttle, int8 two's complement, −127..127
//                        (0 neutral, + forward); −128 is never sent.
//             payload1 = steering, int8, −127..127 (0 centred, + left, i.e.
//                        towards positive ω — after trim and inversion).
//             flags: bit 0 kFlagStop      neutral throttle, the truck must stop
//                    bit 1 kFlagWatchdog  stop because no fresh command came
//                    bit 2 kFlagShutdown  the bridge is exiting
//                    bit 3 kFlagSaturated throttle or steering was clipped
//                    bits 4–7 zero.
//   status:   payload0 = truck flags: bit 0 the truck's own failsafe is
//                        active, bit 1 the radio link is up;
//             payload1 = battery voltage in units of 0.1 V (0: unknown);
//             flags    = 0.
//   CRC-8  polynomial 0x07, initial value 0x00, no reflection, no final XOR
//          (CRC-8/SMBUS; check value 0xF4 for "123456789") over bytes 1..5.
//
// The truck should treat 0.3 s without a valid command frame as a stop of its
// own (the bridge repeats the current frame every resend period, 0.1 s by
// default, so a live bridge never lets that happen).
//
// Receiving (TruckFrameDecoder): bytes before a start byte are skipped and
// counted; a frame whose CRC or type is wrong is counted and only its start
// byte dropped, so that a real frame that began inside it is still found; a
// partial frame waits for its remaining bytes. Nothing a truck sends can make
// the decoder throw or grow without bound.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace omniform::bridge {

inline constexpr uint8_t kStartByte = 0xA5;
inline constexpr uint8_t kCommandFrame = 0x01;
inline constexpr uint8_t kStatusFrame = 0x81;
inline constexpr size_t kFrameSize = 7;

inline constexpr uint8_t kFlagStop = 0x01;
inline constexpr uint8_t kFlagWatchdog = 0x02;
inline constexpr uint8_t kFlagShutdown = 0x04;
inline constexpr uint8_t kFlagSaturated = 0x08;

inline constexpr uint8_t kTruckFailsafe = 0x01;
inline constexpr uint8_t kTruckRadioUp = 0x02;

inline constexpr int kMaxCommand = 127;  ///< |throttle|, |steering| limit in command units

using FrameBytes = std::array<uint8_t, kFrameSize>;

/// CRC-8/SMBUS (poly 0x07, init 0) of `size` bytes.
uint8_t Crc8(const uint8_t* data, size_t size);

/// A host → truck command frame's fields.
struct CommandFrame {
  uint8_t seq = 0;
  int throttle = 0;  ///< −127..127
  int steering = 0;  ///< −127..127
  uint8_t flags = 0;
};

/// A truck → host status frame's fields.
struct StatusFrame {
  uint8_t seq = 0;             ///< last command seq the truck accepted
  uint8_t truck_flags = 0;     ///< kTruckFailsafe | kTruckRadioUp
  uint8_t battery_decivolts = 0;
};

/// Encodes `frame`; throttle and steering are clamped to ±kMaxCommand (the
/// caller saturates first and says so in the flags; the clamp only keeps
/// −128 and overflow off the wire).
FrameBytes EncodeCommandFrame(const CommandFrame& frame);
FrameBytes EncodeStatusFrame(const StatusFrame& frame);

/// What a decoded frame is.
enum class FrameKind { kCommand, kStatus };

struct DecodedFrame {
  FrameKind kind = FrameKind::kStatus;
  CommandFrame command;  ///< when kind == kCommand
  StatusFrame status;    ///< when kind == kStatus
};

/// What a TruckFrameDecoder has seen so far.
struct DecoderCounters {
  uint64_t frames = 0;          ///< well-formed frames
  uint64_t bad_checksum = 0;    ///< 7 bytes from a start byte whose CRC-8 did not match
  uint64_t bad_type = 0;        ///< a correct CRC over an unknown type (or nonzero reserved bits)
  uint64_t skipped_bytes = 0;   ///< bytes dropped while looking for a start byte
  uint64_t dropped_partial = 0; ///< incomplete frames thrown away by Reset()
  uint64_t malformed() const { return bad_checksum + bad_type; }
};

/// Finds frames in a byte stream (either direction).
class TruckFrameDecoder {
 public:
  /// Appends `size` bytes; every complete, well-formed frame is appended to
  /// `*out` in order. Returns the number appended.
  size_t Feed(const uint8_t* data, size_t size, std::vector<DecodedFrame>* out);
  /// Forgets a partial frame (after a reconnect: its rest will never come).
  void Reset();

  const DecoderCounters& counters() const { return counters_; }
  /// Bytes of an incomplete frame waiting for the rest (< kFrameSize).
  size_t pending() const { return size_; }

 private:
  void Scan(std::vector<DecodedFrame>* out, size_t* appended);
  void DropFront(size_t count);

  std::array<uint8_t, 2 * kFrameSize> buffer_{};
  size_t size_ = 0;
  DecoderCounters counters_;
};

}  // namespace omniform::bridge
