// A UDP socket bound to an ephemeral port of the loopback interface, as
// dentibot-telemetry binds one: the tests' receiving end of telemetry.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <string>
#include <vector>

namespace dentibot::test_support {

class LoopbackUdpReceiver {
 public:
  LoopbackUdpReceiver() {
    fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ok_ = fd_ >= 0 && bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    socklen_t len = sizeof a;
    if (ok_) ok_ = getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) == 0;
    port_ = ntohs(a.sin_port);
    int big = 4 << 20;  // room for a burst
    (void)setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
  }
  ~LoopbackUdpReceiver() {
    if (fd_ >= 0) close(fd_);
  }
  LoopbackUdpReceiver(const LoopbackUdpReceiver&) = delete;
  LoopbackUdpReceiver& operator=(const LoopbackUdpReceiver&) = delete;

  bool ok() const { return ok_; }
  std::uint16_t port() const { return port_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  bool waitReadable(int timeout_ms) const {
    pollfd p{fd_, POLLIN, 0};
    return poll(&p, 1, timeout_ms) == 1;
  }
  // Every datagram until none has come for timeout_ms.
  std::vector<std::vector<std::uint8_t>> drain(int timeout_ms = 300) const {
    std::vector<std::vector<std::uint8_t>> out;
    while (waitReadable(timeout_ms)) {
      std::uint8_t buf[2048];
      const ssize_t n = recv(fd_, buf, sizeof buf, 0);
      if (n < 0) break;
      out.emplace_back(buf, buf + n);
    }
    return out;
  }

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
  bool ok_ = false;
};

}  // namespace dentibot::test_support
