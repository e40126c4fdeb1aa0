#include "omniform/bridge/truck_protocol.h"

#include <algorithm>
#include <cstring>

namespace omniform::bridge {
namespace {

uint8_t ToWire(int value) {
  const int clamped = std::clamp(value, -kMaxCommand, kMaxCommand);
  return static_cast<uint8_t>(static_cast<int8_t>(clamped));
}

int FromWire(uint8_t byte) { return static_cast<int>(static_cast<int8_t>(byte)); }

FrameBytes Seal(FrameBytes bytes) {
  bytes[kFrameSize - 1] = Crc8(bytes.data() + 1, kFrameSize - 2);
  return bytes;
}

}  // namespace

uint8_t Crc8(const uint8_t* data, size_t size) {
  uint8_t crc = 0;
  for (size_t i = 0; i < size; ++i) {
    crc = static_cast<uint8_t>(crc ^ data[i]);
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x80) != 0 ? static_cast<uint8_t>((crc << 1) ^ 0x07) : static_cast<uint8_t>(crc << 1);
    }
  }
  return crc;
}

FrameBytes EncodeCommandFrame(const CommandFrame& frame) {
  return Seal({kStartByte, kCommandFrame, frame.seq, ToWire(frame.throttle), ToWire(frame.steering),
               static_cast<uint8_t>(frame.flags & 0x0F), 0});
}

FrameBytes EncodeStatusFrame(const StatusFrame& frame) {
  return Seal({kStartByte, kStatusFrame, frame.seq, frame.truck_flags, frame.battery_decivolts, 0, 0});
}

size_t TruckFrameDecoder::Feed(const uint8_t* data, size_t size, std::vector<DecodedFrame>* out) {
  size_t appended = 0;
  for (size_t i = 0; i < size; ++i) {
    buffer_[size_++] = data[i];
    Scan(out, &appended);
  }
  return appended;
}

void TruckFrameDecoder::Reset() {
  if (size_ > 0) ++counters_.dropped_partial;
  size_ = 0;
}

void TruckFrameDecoder::DropFront(size_t count) {
  std::memmove(buffer_.data(), buffer_.data() + count, size_ - count);
  size_ -= count;
}

// Invariant on return: buffer_ is empty or starts with a start byte and holds
// fewer than kFrameSize bytes.
void TruckFrameDecoder::Scan(std::vector<DecodedFrame>* out, size_t* appended) {
  for (;;) {
    size_t garbage = 0;
    while (garbage < size_ && buffer_[garbage] != kStartByte) ++garbage;
    if (garbage > 0) {
      counters_.skipped_bytes += garbage;
      DropFront(garbage);
    }
    if (size_ < kFrameSize) return;
    const uint8_t* f = buffer_.data();
    if (Crc8(f + 1, kFrameSize - 2) != f[kFrameSize - 1]) {
      ++counters_.bad_checksum;
      // Only the start byte goes: a real frame may begin inside these bytes.
      DropFront(1);
      continue;
    }
    DecodedFrame decoded;
    bool known = true;
    if (f[1] == kCommandFrame && (f[5] & 0xF0) == 0) {
      decoded.kind = FrameKind::kCommand;
      decoded.command = {f[2], FromWire(f[3]), FromWire(f[4]), f[5]};
      known = decoded.command.throttle >= -kMaxCommand && decoded.command.steering >= -kMaxCommand;
    } else if (f[1] == kStatusFrame && f[5] == 0) {
      decoded.kind = FrameKind::kStatus;
      decoded.status = {f[2], f[3], f[4]};
    } else {
      known = false;
    }
    if (!known) {
      ++counters_.bad_type;
      DropFront(1);
      continue;
    }
    ++counters_.frames;
    out->push_back(decoded);
    ++*appended;
    DropFront(kFrameSize);
  }
}

}  // namespace omniform::bridge
