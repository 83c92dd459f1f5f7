// The NMEA bridge's outputs (nmea_wire.hpp).
#include "nmea_wire.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "node_util.hpp"

namespace nomoto::lcm_node {

speed_t baud_flag(int baud) {
  switch (baud) {
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    default: return B0;
  }
}

Wire::Wire(const NmeaNodeOptions& o) : blocking_(o.common.clock == Clock::kLockstep) {
  for (const auto& target : o.udp) open_udp(target, o.broadcast);
  if (o.tcp_port >= 0) open_tcp(o.tcp_port);
  if (o.pty) open_pty(o.baud);
  if (!o.serial.empty()) open_serial(o.serial, o.baud);
}

Wire::~Wire() {
  for (int fd : udp_) close(fd);
  for (int fd : clients_) close(fd);
  if (listen_ >= 0) close(listen_);
  if (line_ >= 0) {
    // The reader gets the last sentences: a pty's master that closes with
    // output unread discards it (13.6 kB of 208 kB lost at the end of a
    // lockstep run read at 64 kB/s). Waits while the line drains, until
    // it is empty or makes no progress for 2 s (no reader).
    tcdrain(line_);
    double last_progress = mono_s();
    for (int left = pending_output(), was = left; left > 0 && mono_s() - last_progress < 2.0 && !stop_requested();
         was = left, left = pending_output()) {
      if (left < was) last_progress = mono_s();
      usleep(5000);
    }
    if (const int left = pending_output(); left > 0)
      std::fprintf(stderr, "nmea: %d bytes left unread on the line (its reader stopped reading)\n", left);
    close(line_);
  }
  if (slave_ >= 0) close(slave_);
}

int Wire::pending_output() const {
  int n = 0;
  if (slave_ >= 0) return ioctl(slave_, FIONREAD, &n) == 0 ? n : 0;
  return ioctl(line_, TIOCOUTQ, &n) == 0 ? n : 0;
}

void Wire::send(const std::string& sentence) {
  const std::string s = sentence + "\r\n";
  for (size_t i = 0; i < udp_.size(); ++i)
    if (sendto(udp_[i], s.data(), s.size(), 0, reinterpret_cast<const sockaddr*>(&udp_to_[i]), sizeof udp_to_[i]) < 0)
      ++send_errors_;
  accept_clients();
  for (size_t i = 0; i < clients_.size();) {
    if (::send(clients_[i], s.data(), s.size(), MSG_NOSIGNAL | MSG_DONTWAIT) != static_cast<ssize_t>(s.size())) {
      std::fprintf(stderr, "nmea: TCP client %zu dropped (%s): it does not keep up or has gone\n", i, std::strerror(errno));
      close(clients_[i]);
      clients_.erase(clients_.begin() + static_cast<long>(i));
      continue;
    }
    ++i;
  }
  if (line_ >= 0) {
    // (lockstep: the line is blocking and takes every sentence, at its
    // own pace; realtime: a sentence the line cannot take now is dropped)
    size_t done = 0;
    while (done < s.size()) {
      const ssize_t n = write(line_, s.data() + done, s.size() - done);
      if (n > 0) {
        done += static_cast<size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR && !stop_requested()) continue;
      ++dropped_;
      break;
    }
  }
  bytes_ += static_cast<long>(s.size());
}

void Wire::accept_clients() {
  if (listen_ < 0) return;
  for (;;) {
    const int c = accept(listen_, nullptr, nullptr);
    if (c < 0) return;
    fcntl(c, F_SETFL, O_NONBLOCK);
    clients_.push_back(c);
    std::fprintf(stderr, "nmea: TCP client connected (%zu)\n", clients_.size());
  }
}

void Wire::open_udp(const std::string& target, bool broadcast) {
  const auto colon = target.rfind(':');
  if (colon == std::string::npos) throw std::invalid_argument("--udp " + target + ": expected HOST:PORT");
  addrinfo hints{}, *res = nullptr;
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  if (getaddrinfo(target.substr(0, colon).c_str(), target.substr(colon + 1).c_str(), &hints, &res) != 0 || !res)
    throw std::invalid_argument("--udp " + target + ": cannot resolve the host or port");
  sockaddr_in to{};
  std::memcpy(&to, res->ai_addr, sizeof to);
  freeaddrinfo(res);
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  const int on = 1;
  if (fd < 0 || (broadcast && setsockopt(fd, SOL_SOCKET, SO_BROADCAST, &on, sizeof on) < 0))
    throw std::runtime_error("--udp " + target + ": " + std::strerror(errno));
  udp_.push_back(fd);
  udp_to_.push_back(to);
}

void Wire::open_tcp(int port) {
  listen_ = socket(AF_INET, SOCK_STREAM, 0);
  const int on = 1;
  setsockopt(listen_, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  if (bind(listen_, reinterpret_cast<sockaddr*>(&a), sizeof a) < 0 || listen(listen_, 8) < 0)
    throw std::runtime_error("--tcp " + std::to_string(port) + ": " + std::strerror(errno));
  fcntl(listen_, F_SETFL, O_NONBLOCK);
  std::fprintf(stderr, "nmea: TCP server on port %d\n", port);
}

void Wire::open_pty(int baud) {
  line_ = posix_openpt(O_RDWR | O_NOCTTY | (blocking_ ? 0 : O_NONBLOCK));
  if (line_ < 0 || grantpt(line_) < 0 || unlockpt(line_) < 0)
    throw std::runtime_error(std::string("--pty: ") + std::strerror(errno));
  pty_path = ptsname(line_);
  termios t{};
  tcgetattr(line_, &t);
  cfmakeraw(&t);
  cfsetospeed(&t, baud_flag(baud));
  tcsetattr(line_, TCSANOW, &t);
  slave_ = open(pty_path.c_str(), O_RDWR | O_NOCTTY);
  if (slave_ < 0) throw std::runtime_error("--pty " + pty_path + ": " + std::strerror(errno));
  std::printf("pty %s\n", pty_path.c_str());
  std::fflush(stdout);
}

void Wire::open_serial(const std::string& dev, int baud) {
  line_ = open(dev.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (line_ < 0) throw std::runtime_error("--serial " + dev + ": " + std::strerror(errno));
  if (blocking_) fcntl(line_, F_SETFL, 0);
  termios t{};
  if (tcgetattr(line_, &t) < 0) throw std::runtime_error("--serial " + dev + ": not a terminal: " + std::strerror(errno));
  cfmakeraw(&t);
  cfsetispeed(&t, baud_flag(baud));
  cfsetospeed(&t, baud_flag(baud));
  t.c_cflag |= CLOCAL | CREAD;
  tcsetattr(line_, TCSANOW, &t);
}

}  // namespace nomoto::lcm_node
