#include "dentibot/drivers/udp_sender.h"

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace dentibot::drivers {

bool parseUdpEndpoint(const char* text, UdpEndpoint& out, char* why, std::size_t why_size) {
  out = UdpEndpoint{};
  const char* colon = std::strrchr(text, ':');
  if (colon == nullptr || colon == text) {
    std::snprintf(why, why_size, "\"%s\": expected HOST:PORT", text);
    return false;
  }
  const auto host_length = static_cast<std::size_t>(colon - text);
  if (host_length >= sizeof out.host) {
    std::snprintf(why, why_size, "\"%s\": host too long", text);
    return false;
  }
  std::memcpy(out.host, text, host_length);
  char* end = nullptr;
  errno = 0;
  const long port = std::strtol(colon + 1, &end, 10);
  if (colon[1] == '\0' || *end != '\0' || errno != 0 || port < 1 || port > 65535) {
    std::snprintf(why, why_size, "\"%s\": port must be 1-65535", text);
    return false;
  }
  out.port = static_cast<std::uint16_t>(port);
  in_addr a{};
  if (std::strcmp(out.host, "localhost") != 0 && inet_pton(AF_INET, out.host, &a) != 1) {
    std::snprintf(why, why_size, "\"%s\": host must be a numeric IPv4 address or localhost", text);
    return false;
  }
  return true;
}

bool UdpSender::open(const UdpEndpoint& to, char* why, std::size_t why_size) {
  close();
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(to.port);
  const char* host = std::strcmp(to.host, "localhost") == 0 ? "127.0.0.1" : to.host;
  if (inet_pton(AF_INET, host, &a.sin_addr) != 1) {
    std::snprintf(why, why_size, "%s:%u: not a numeric IPv4 address", to.host, static_cast<unsigned>(to.port));
    return false;
  }
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    std::snprintf(why, why_size, "socket: %s", std::strerror(errno));
    return false;
  }
  // Connected: the kernel takes datagrams from this peer only, and we
  // never read them; shut the receiving side as well.
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    std::snprintf(why, why_size, "connect %s:%u: %s", to.host, static_cast<unsigned>(to.port), std::strerror(errno));
    close();
    return false;
  }
  (void)::shutdown(fd_, SHUT_RD);
  return true;
}

void UdpSender::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

UdpSender::Result UdpSender::send(const std::uint8_t* data, std::size_t size) {
  if (fd_ < 0) {
    ++failed_;
    last_errno_ = EBADF;
    return Result::kFailed;
  }
  const ssize_t n = ::send(fd_, data, size, MSG_DONTWAIT | MSG_NOSIGNAL);
  if (n == static_cast<ssize_t>(size)) {
    ++sent_;
    return Result::kSent;
  }
  last_errno_ = n < 0 ? errno : EMSGSIZE;
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == ENOBUFS || errno == ECONNREFUSED)) {
    ++dropped_;
    return Result::kDropped;
  }
  ++failed_;
  return Result::kFailed;
}

std::uint16_t UdpSender::localPort() const {
  if (fd_ < 0) return 0;
  sockaddr_in a{};
  socklen_t len = sizeof a;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) != 0) return 0;
  return ntohs(a.sin_port);
}

}  // namespace dentibot::drivers
