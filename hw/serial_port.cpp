#include "hw/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace roughscan::hw {

namespace {

speed_t BaudConstant(int baud) {
  switch (baud) {
    case 1200:
      return B1200;
    case 2400:
      return B2400;
    case 4800:
      return B4800;
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    default:
      return 0;
  }
}

std::string Reason(int err) { return std::strerror(err); }

bool IsGone(int err) { return err == ENOENT || err == ENODEV || err == ENXIO || err == EIO; }

}  // namespace

SerialPort::~SerialPort() { Close(); }

void SerialPort::Open(const std::string& path, int baud) {
  Close();
  const speed_t speed = BaudConstant(baud);
  if (speed == 0)
    throw SerialError(path + ": unsupported baud rate " + std::to_string(baud), false, false);
  // Non-blocking open so a port without carrier does not hang; reads use poll.
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    throw SerialError(path + ": cannot open serial port (" + Reason(err) + ")", IsGone(err),
                      err == EBUSY || err == EACCES);
  }
  // Exclusive use: an advisory lock (what other serial tools check) plus TIOCEXCL.
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    throw SerialError(path + ": serial port is busy (locked by another process)", false, true);
  }
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    const int err = errno;
    ::close(fd);
    throw SerialError(path + ": not a serial port (" + Reason(err) + ")", err != ENOTTY, false);
  }
  // Raw 8N1, no flow control, reads return what is there (poll does the waiting).
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~(CSTOPB | CRTSCTS | PARENB);
  tio.c_iflag &= ~(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
    const int err = errno;
    ::close(fd);
    throw SerialError(path + ": cannot configure serial port (" + Reason(err) + ")", false, false);
  }
  ::ioctl(fd, TIOCEXCL);
  ::tcflush(fd, TCIOFLUSH);
  fd_ = fd;
  path_ = path;
}

void SerialPort::Close() {
  if (fd_ >= 0) {
    ::ioctl(fd_, TIOCNXCL);
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
  fd_ = -1;
}

void SerialPort::Write(std::string_view bytes, std::chrono::milliseconds timeout) {
  if (fd_ < 0) throw SerialError(path_ + ": serial port is not open", true, false);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::size_t done = 0;
  // Write in pieces, waiting for room with poll until the deadline.
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    const int err = errno;
    if (n < 0 && err != EAGAIN && err != EINTR)
      throw SerialError(path_ + ": write failed (" + Reason(err) + ")", IsGone(err), false);
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) throw SerialError(path_ + ": write timed out", false, false);
    pollfd p{fd_, POLLOUT, 0};
    ::poll(&p, 1, static_cast<int>(left.count()));
    if (p.revents & (POLLHUP | POLLERR | POLLNVAL))
      throw SerialError(path_ + ": device hung up while writing", true, false);
  }
}

std::size_t SerialPort::ReadSome(std::string& out, std::chrono::steady_clock::time_point deadline) {
  if (fd_ < 0) throw SerialError(path_ + ": serial port is not open", true, false);
  char buf[256];
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, std::max<int>(0, static_cast<int>(left.count())));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw SerialError(path_ + ": poll failed (" + Reason(errno) + ")", false, false);
    if (r == 0) return 0;
    if (p.revents & POLLIN) {
      const ssize_t n = ::read(fd_, buf, sizeof buf);
      if (n > 0) {
        out.append(buf, static_cast<std::size_t>(n));
        return static_cast<std::size_t>(n);
      }
      const int err = errno;
      if (n < 0 && (err == EAGAIN || err == EINTR)) continue;
      // A read of 0 bytes after POLLIN, or EIO: the other end is gone.
      throw SerialError(path_ + ": device disconnected (" +
                            (n == 0 ? std::string("end of file") : Reason(err)) + ")",
                        true, false);
    }
    if (p.revents & (POLLHUP | POLLERR | POLLNVAL))
      throw SerialError(path_ + ": device disconnected (hang-up)", true, false);
  }
}

void SerialPort::DiscardInput() {
  if (fd_ < 0) return;
  ::tcflush(fd_, TCIFLUSH);
  // A pseudo-terminal may ignore tcflush on the slave side: drain what is readable.
  char buf[256];
  while (::read(fd_, buf, sizeof buf) > 0) {
  }
}

void SerialPort::SetModemLine(ModemLine line, bool on) {
  if (fd_ < 0) throw SerialError(path_ + ": serial port is not open", true, false);
  int bits = line == ModemLine::kRts ? TIOCM_RTS : TIOCM_DTR;
  if (::ioctl(fd_, on ? TIOCMBIS : TIOCMBIC, &bits) != 0) {
    const int err = errno;
    throw SerialError(path_ + ": cannot " + (on ? "raise " : "lower ") +
                          (line == ModemLine::kRts ? "RTS" : "DTR") +
                          " (the device has no modem control lines: " + Reason(err) + ")",
                      IsGone(err), false);
  }
}

}  // namespace roughscan::hw
