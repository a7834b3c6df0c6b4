#include "dentibot/drivers/tcp_message_channel.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace dentibot::drivers {

namespace {

hal::TimeNs monotonicNow() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<hal::TimeNs>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

int pollMs(hal::TimeNs deadline_ns) {
  const hal::TimeNs left = deadline_ns - monotonicNow();
  if (left <= 0) return 0;
  return static_cast<int>((left + 999'999) / 1'000'000);
}

bool setNonBlocking(int fd) {
  const int flags = fcntl(fd, F_GETFL, 0);
  return flags >= 0 && fcntl(fd, F_SETFL, flags | O_NONBLOCK) == 0;
}

void setNoDelay(int fd) {
  const int one = 1;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);  // small messages, no Nagle delay
}

}  // namespace

TcpMessageChannel::TcpMessageChannel(int fd) : fd_(fd) {
  if (fd_ >= 0) {
    setNonBlocking(fd_);
    setNoDelay(fd_);
  }
}

TcpMessageChannel::~TcpMessageChannel() { close(); }

void TcpMessageChannel::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  rx_len_ = tx_len_ = 0;
  discarding_ = false;
}

bool TcpMessageChannel::reconnect(hal::TimeNs timeout_ns) {
  if (peer_port_ == 0) return false;
  std::array<char, 16> ip = peer_ip_;
  return connectTo(ip.data(), peer_port_, timeout_ns);
}

bool TcpMessageChannel::connectTo(const char* ipv4, std::uint16_t port, hal::TimeNs timeout_ns) {
  close();
  rx_len_ = 0;
  tx_len_ = 0;
  discarding_ = false;
  const std::size_t ip_len = std::strlen(ipv4);
  if (ip_len < peer_ip_.size()) {
    std::memcpy(peer_ip_.data(), ipv4, ip_len + 1);
    peer_port_ = port;
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  if (inet_pton(AF_INET, ipv4, &addr.sin_addr) != 1) return false;
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  if (!setNonBlocking(fd)) {
    ::close(fd);
    return false;
  }
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    if (errno != EINPROGRESS) {
      ::close(fd);
      return false;
    }
    pollfd p{fd, POLLOUT, 0};
    const hal::TimeNs deadline = monotonicNow() + timeout_ns;
    int err = 0;
    socklen_t len = sizeof err;
    if (poll(&p, 1, pollMs(deadline)) != 1 || getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) != 0 || err != 0) {
      ::close(fd);
      return false;
    }
  }
  setNoDelay(fd);
  fd_ = fd;
  return true;
}

bool TcpMessageChannel::flush() {
  std::size_t sent = 0;
  while (sent < tx_len_) {
    const ssize_t n = ::send(fd_, tx_.data() + sent, tx_len_ - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    close();
    return false;
  }
  std::memmove(tx_.data(), tx_.data() + sent, tx_len_ - sent);
  tx_len_ -= sent;
  return true;
}

hal::ChannelResult TcpMessageChannel::send(const char* text, std::size_t length) {
  if (fd_ < 0) return hal::ChannelResult::kClosed;
  if (tx_len_ + length + 1 > tx_.size()) {
    if (!flush()) return hal::ChannelResult::kClosed;
    if (tx_len_ + length + 1 > tx_.size()) {
      ++overflows_;
      return hal::ChannelResult::kOverflow;  // the peer has not read for kBufferSize bytes
    }
  }
  std::memcpy(tx_.data() + tx_len_, text, length);
  tx_len_ += length;
  tx_[tx_len_++] = '\0';
  return flush() ? hal::ChannelResult::kOk : hal::ChannelResult::kClosed;
}

bool TcpMessageChannel::takeMessage(char* buffer, std::size_t capacity, std::size_t& length,
                                    hal::ChannelResult& result) {
  std::size_t start = 0;
  for (std::size_t i = 0; i < rx_len_; ++i) {
    if (rx_[i] != '\0' && rx_[i] != '\n') continue;
    const std::size_t n = i - start;
    const bool was_discarding = discarding_;
    discarding_ = false;
    if (n == 0 || was_discarding) {  // empty message (NUL after newline) or the tail of a dropped one
      start = i + 1;
      if (was_discarding) {
        std::memmove(rx_.data(), rx_.data() + start, rx_len_ - start);
        rx_len_ -= start;
        ++overflows_;
        result = hal::ChannelResult::kOverflow;
        return true;
      }
      continue;
    }
    if (n + 1 > capacity) {
      result = hal::ChannelResult::kOverflow;
      ++overflows_;
    } else {
      std::memcpy(buffer, rx_.data() + start, n);
      buffer[n] = '\0';
      length = n;
      result = hal::ChannelResult::kOk;
    }
    start = i + 1;
    std::memmove(rx_.data(), rx_.data() + start, rx_len_ - start);
    rx_len_ -= start;
    return true;
  }
  // No terminator yet: drop the empty prefix; a full buffer without one is
  // a message longer than the buffer, dropped up to its terminator.
  std::memmove(rx_.data(), rx_.data() + start, rx_len_ - start);
  rx_len_ -= start;
  if (rx_len_ == rx_.size()) {
    rx_len_ = 0;
    discarding_ = true;
  }
  return false;
}

hal::ChannelResult TcpMessageChannel::receive(char* buffer, std::size_t capacity, std::size_t& length,
                                              hal::TimeNs deadline_ns) {
  hal::ChannelResult result = hal::ChannelResult::kTimeout;
  for (;;) {
    if (takeMessage(buffer, capacity, length, result)) return result;
    if (fd_ < 0) return hal::ChannelResult::kClosed;
    if (tx_len_ > 0 && !flush()) return hal::ChannelResult::kClosed;
    const ssize_t n = ::recv(fd_, rx_.data() + rx_len_, rx_.size() - rx_len_, MSG_DONTWAIT);
    if (n > 0) {
      rx_len_ += static_cast<std::size_t>(n);
      continue;
    }
    if (n == 0) {
      close();
      return hal::ChannelResult::kClosed;
    }
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      close();
      return hal::ChannelResult::kError;
    }
    const int ms = pollMs(deadline_ns);
    if (ms == 0) return hal::ChannelResult::kTimeout;
    pollfd p{fd_, POLLIN, 0};
    const int r = poll(&p, 1, ms);
    if (r == 0) return hal::ChannelResult::kTimeout;
    if (r < 0 && errno != EINTR) return hal::ChannelResult::kError;
  }
}

TcpListener::~TcpListener() {
  if (fd_ >= 0) ::close(fd_);
}

bool TcpListener::listenOn(const char* ipv4, std::uint16_t port) {
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  const int one = 1;
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  socklen_t len = sizeof addr;
  if (inet_pton(AF_INET, ipv4, &addr.sin_addr) != 1 || bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      listen(fd, 2) != 0 || getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    ::close(fd);
    return false;
  }
  fd_ = fd;
  port_ = ntohs(addr.sin_port);
  return true;
}

int TcpListener::accept(hal::TimeNs timeout_ns) {
  if (fd_ < 0) return -1;
  pollfd p{fd_, POLLIN, 0};
  if (poll(&p, 1, static_cast<int>(timeout_ns / 1'000'000)) != 1) return -1;
  return ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
}

}  // namespace dentibot::drivers
