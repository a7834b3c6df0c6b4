#include "dentibot/sim/wire/robot_control_port.h"

#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>

namespace dentibot::sim::wire {

void TextStreamChannel::adopt(int fd) {
  close();
  fd_ = fd;
  peer_closed_ = false;
  in_used_ = 0;
  discarding_ = false;
}

void TextStreamChannel::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  in_used_ = 0;
}

hal::ChannelResult TextStreamChannel::send(const char* text, std::size_t length) {
  if (!connected()) return hal::ChannelResult::kClosed;
  char out[kMaxMessage + 1];
  if (length > kMaxMessage) return hal::ChannelResult::kOverflow;
  std::memcpy(out, text, length);
  out[length] = '\0';
  std::size_t done = 0;
  while (done < length + 1) {
    const ssize_t n = ::send(fd_, out + done, length + 1 - done, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      // A client that does not read: the robot's send buffer is full. The
      // message is cut here and the connection is dropped (a half-sent
      // message cannot be taken back).
      peer_closed_ = true;
      return hal::ChannelResult::kError;
    } else {
      peer_closed_ = true;
      return hal::ChannelResult::kClosed;
    }
  }
  return hal::ChannelResult::kOk;
}

bool TextStreamChannel::fill() {
  while (in_used_ < in_.size()) {
    const ssize_t n = ::recv(fd_, in_.data() + in_used_, in_.size() - in_used_, MSG_DONTWAIT);
    if (n > 0) {
      in_used_ += static_cast<std::size_t>(n);
      bytes_in_ += static_cast<std::uint64_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return true;
    peer_closed_ = true;  // EOF or a reset
    return false;
  }
  return true;
}

bool TextStreamChannel::sendRaw(const void* bytes, std::size_t n) {
  if (!connected()) return false;
  const auto* p = static_cast<const std::uint8_t*>(bytes);
  std::size_t done = 0;
  while (done < n) {
    const ssize_t k = ::send(fd_, p + done, n - done, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (k > 0) {
      done += static_cast<std::size_t>(k);
    } else if (k < 0 && errno == EINTR) {
      continue;
    } else {
      return false;
    }
  }
  return true;
}

hal::ChannelResult TextStreamChannel::receive(char* buffer, std::size_t capacity, std::size_t& length, hal::TimeNs) {
  length = 0;
  if (fd_ < 0) return hal::ChannelResult::kClosed;
  const bool open = fill();
  for (;;) {
    std::size_t end = 0;
    while (end < in_used_ && in_[end] != '\0' && in_[end] != '\n') ++end;
    if (end == in_used_) {
      if (in_used_ == in_.size()) {  // no terminator in the whole buffer: over-long, dropped
        in_used_ = 0;
        discarding_ = true;
        return hal::ChannelResult::kOverflow;
      }
      return open ? hal::ChannelResult::kTimeout : hal::ChannelResult::kClosed;
    }
    const bool was_discarding = discarding_;
    discarding_ = false;
    const std::size_t n = end;
    const bool fits = n + 1 <= capacity && n <= kMaxMessage;
    if (fits && !was_discarding) {
      std::memcpy(buffer, in_.data(), n);
      buffer[n] = '\0';
      length = n;
    }
    std::memmove(in_.data(), in_.data() + end + 1, in_used_ - end - 1);
    in_used_ -= end + 1;
    if (was_discarding) continue;  // the tail of an over-long message
    if (n == 0) continue;          // an empty message (a NUL after a newline)
    return fits ? hal::ChannelResult::kOk : hal::ChannelResult::kOverflow;
  }
}

RobotControlPort::~RobotControlPort() {
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

namespace {

// A non-blocking TCP listener on address:port; its port in `bound`.
int listenTcp(const char* what, const char* address, std::uint16_t port, std::uint16_t& bound, char* why,
              std::size_t why_size) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  if (inet_pton(AF_INET, address, &a.sin_addr) != 1) {
    std::snprintf(why, why_size, "%s: not a numeric IPv4 address", address);
    return false;
  }
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  const int one = 1;
  if (fd < 0 || ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0 ||
      ::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0 || ::listen(fd, 4) != 0) {
    std::snprintf(why, why_size, "%s %s:%u: %s", what, address, static_cast<unsigned>(port), std::strerror(errno));
    if (fd >= 0) ::close(fd);
    return -1;
  }
  socklen_t len = sizeof a;
  (void)::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  bound = ntohs(a.sin_port);
  return fd;
}

}  // namespace

bool RobotControlPort::listen(const char* address, std::uint16_t port, char* why, std::size_t why_size) {
  listen_fd_ = listenTcp("control port", address, port, port_, why, why_size);
  return listen_fd_ >= 0;
}

bool RobotControlPort::poll() {
  bool taken = false;
  for (;;) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) return taken;
    if (!client_.connected()) {
      const int one = 1;
      (void)::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      client_.adopt(fd);
      ++served_;
      taken = true;
    } else {
      static constexpr char kRefusal[] = "[3001][Another user is already connected, closing connection.]";
      (void)::send(fd, kRefusal, sizeof kRefusal, MSG_NOSIGNAL | MSG_DONTWAIT);  // with its NUL
      ::close(fd);
      ++refused_;
    }
  }
}

MonitoringPort::~MonitoringPort() {
  for (std::size_t i = 0; i < count_; ++i) ::close(clients_[i]);
  if (listen_fd_ >= 0) ::close(listen_fd_);
}

bool MonitoringPort::listen(const char* address, std::uint16_t port, char* why, std::size_t why_size) {
  listen_fd_ = listenTcp("monitoring port", address, port, port_, why, why_size);
  return listen_fd_ >= 0;
}

void MonitoringPort::remove(std::size_t i) {
  ::close(clients_[i]);
  clients_[i] = clients_[--count_];
}

std::uint32_t MonitoringPort::poll() {
  std::uint32_t added = 0;
  for (;;) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) break;
    if (count_ == kMaxClients) {
      ::close(fd);
      continue;
    }
    const int one = 1;
    (void)::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    clients_[count_++] = fd;
    ++served_;
    ++added;
  }
  for (std::size_t i = 0; i < count_;) {
    char sink[256];
    bool gone = false;
    for (;;) {
      const ssize_t n = ::recv(clients_[i], sink, sizeof sink, MSG_DONTWAIT);
      if (n > 0) continue;  // the port is output only
      gone = n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR);
      break;
    }
    if (gone) {
      remove(i);
    } else {
      ++i;
    }
  }
  return added;
}

hal::ChannelResult MonitoringPort::send(const char* text, std::size_t length) {
  if (length > TextStreamChannel::kMaxMessage) return hal::ChannelResult::kOverflow;
  char out[TextStreamChannel::kMaxMessage + 1];
  std::memcpy(out, text, length);
  out[length] = '\0';
  for (std::size_t i = 0; i < count_;) {
    const ssize_t n = ::send(clients_[i], out, length + 1, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n == static_cast<ssize_t>(length + 1)) {
      ++i;
    } else {
      remove(i);  // gone, or too slow to take the stream: a half-sent message cannot be taken back
    }
  }
  return hal::ChannelResult::kOk;
}

}  // namespace dentibot::sim::wire
