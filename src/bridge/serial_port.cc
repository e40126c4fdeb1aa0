#include "omniform/bridge/serial_port.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace omniform::bridge {
namespace {

// The termios speed of each of config::SupportedBaudRates().
bool SpeedOf(int baud, speed_t* speed) {
  switch (baud) {
    case 1200: *speed = B1200; return true;
    case 2400: *speed = B2400; return true;
    case 4800: *speed = B4800; return true;
    case 9600: *speed = B9600; return true;
    case 19200: *speed = B19200; return true;
    case 38400: *speed = B38400; return true;
    case 57600: *speed = B57600; return true;
    case 115200: *speed = B115200; return true;
    case 230400: *speed = B230400; return true;
    case 460800: *speed = B460800; return true;
    case 500000: *speed = B500000; return true;
    case 921600: *speed = B921600; return true;
    case 1000000: *speed = B1000000; return true;
    default: return false;
  }
}

// errno values that mean the device is gone rather than busy.
bool Vanished(int error) { return error == EIO || error == ENXIO || error == ENODEV || error == EBADF; }

std::string Describe(const std::string& what, const std::string& path, int error) {
  return what + " " + path + ": " + std::strerror(error);
}

}  // namespace

SerialPort::SerialPort(std::string path, int baud) : path_(std::move(path)), baud_(baud) {
  speed_t speed;
  if (!SpeedOf(baud, &speed)) {
    throw std::invalid_argument("SerialPort " + path_ + ": unsupported baud rate " + std::to_string(baud));
  }
}

SerialPort::~SerialPort() { Close(); }

void SerialPort::Close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool SerialPort::Open(std::string* error) {
  Close();
  const int fd = ::open(path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    *error = Describe("open", path_, errno);
    return false;
  }
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    *error = Describe("configure", path_, errno);  // ENOTTY: not a serial device
    ::close(fd);
    return false;
  }
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;                   // ignore modem lines, enable the receiver
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);  // 8N1, no flow control
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  speed_t speed = B115200;
  SpeedOf(baud_, &speed);
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0 || ::tcsetattr(fd, TCSANOW, &tio) != 0) {
    *error = Describe("configure", path_, errno);
    ::close(fd);
    return false;
  }
  ::tcflush(fd, TCIOFLUSH);  // nothing stale from before the (re)connect
  fd_ = fd;
  return true;
}

SerialStatus SerialPort::Write(const uint8_t* data, size_t size, std::string* error) {
  if (fd_ < 0) {
    *error = path_ + ": not open";
    return SerialStatus::kClosed;
  }
  size_t written = 0;
  while (written < size) {
    const ssize_t n = ::write(fd_, data + written, size - written);
    if (n > 0) {
      written += static_cast<size_t>(n);
      continue;
    }
    const int e = n < 0 ? errno : EAGAIN;
    if (e == EINTR) continue;
    if (e == EAGAIN) {
      // The output buffer is full: the other end is not reading. Wait a little.
      pollfd p{fd_, POLLOUT, 0};
      const int ready = ::poll(&p, 1, 50);
      if (ready > 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) {
        *error = path_ + ": hung up";
        return SerialStatus::kClosed;
      }
      if (ready > 0) continue;
      *error = path_ + ": output buffer full (the device is not reading)";
      return SerialStatus::kWouldBlock;
    }
    *error = Describe("write", path_, e);
    return Vanished(e) ? SerialStatus::kClosed : SerialStatus::kError;
  }
  return SerialStatus::kOk;
}

SerialStatus SerialPort::Read(uint8_t* buffer, size_t capacity, size_t* got, std::string* error) {
  *got = 0;
  if (fd_ < 0) {
    *error = path_ + ": not open";
    return SerialStatus::kClosed;
  }
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, 0);
  if (ready < 0) {
    if (errno == EINTR) return SerialStatus::kWouldBlock;
    *error = Describe("poll", path_, errno);
    return SerialStatus::kError;
  }
  if (ready == 0) return SerialStatus::kWouldBlock;
  if ((p.revents & POLLIN) == 0) {
    *error = path_ + ": hung up";
    return SerialStatus::kClosed;
  }
  const ssize_t n = ::read(fd_, buffer, capacity);
  if (n > 0) {
    *got = static_cast<size_t>(n);
    return SerialStatus::kOk;
  }
  if (n == 0) {
    *error = path_ + ": end of file (hung up)";
    return SerialStatus::kClosed;
  }
  const int e = errno;
  if (e == EAGAIN || e == EINTR) return SerialStatus::kWouldBlock;
  *error = Describe("read", path_, e);
  return Vanished(e) ? SerialStatus::kClosed : SerialStatus::kError;
}

}  // namespace omniform::bridge
