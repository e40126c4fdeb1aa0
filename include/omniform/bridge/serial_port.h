#pragma once
// SerialPort: one serial device (a USB–serial adapter, the radio's UART, or a
// pseudo-terminal in tests) in raw mode through termios: 8 data bits, no
// parity, one stop bit, no flow control, no echo, no line editing; opened
// non-blocking with O_NOCTTY so that it can never become the controlling
// terminal. Close() and Open() again reopen the same path — a device that
// vanished (unplugged adapter: reads and writes fail with EIO/ENXIO/ENODEV,
// or the read end hangs up) comes back under the same path, best through a
// udev symlink (/dev/serial/by-id/…).
//
// Failures are status values with errno's text, never exceptions: a vanished
// device is an outcome the bridge expects. Not thread-safe: one owner thread.

#include <cstddef>
#include <cstdint>
#include <string>

namespace omniform::bridge {

enum class SerialStatus {
  kOk,
  kWouldBlock,  ///< nothing to read now (or the write buffer is full for good)
  kClosed,      ///< the port is not open, or the device hung up / vanished
  kError,       ///< another failure (errno text in the message)
};

class SerialPort {
 public:
  /// `baud` must be one of config::SupportedBaudRates(); std::invalid_argument otherwise.
  SerialPort(std::string path, int baud);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  /// Opens (or reopens) the device and configures it; on failure returns
  /// false and sets `*error` ("open /dev/ttyUSB0: No such file or directory").
  bool Open(std::string* error);
  void Close();
  bool is_open() const { return fd_ >= 0; }

  /// Writes all `size` bytes (waiting up to 50 ms for room in the buffer).
  /// kClosed when the device vanished: the caller Close()s and reopens later.
  SerialStatus Write(const uint8_t* data, size_t size, std::string* error);
  /// Reads what is available now, up to `capacity` bytes, into `buffer`;
  /// `*got` is the count. kWouldBlock when nothing is there.
  SerialStatus Read(uint8_t* buffer, size_t capacity, size_t* got, std::string* error);

  const std::string& path() const { return path_; }
  int baud() const { return baud_; }

 private:
  std::string path_;
  int baud_;
  int fd_ = -1;
};

}  // namespace omniform::bridge
