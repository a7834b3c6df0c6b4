// A send-only UDP socket for telemetry: connected to one destination, never
// read, non-blocking. A datagram the kernel cannot take at once (buffer
// full) or that has no listener yet (ICMP port unreachable) is dropped and
// counted: the sender never waits. No allocation after open().
#pragma once

#include <cstddef>
#include <cstdint>

namespace dentibot::drivers {

struct UdpEndpoint {
  char host[64] = {};   // a numeric IPv4 address ("192.168.0.20") or "localhost"
  std::uint16_t port = 0;
};

// "HOST:PORT"; false with the reason in why.
bool parseUdpEndpoint(const char* text, UdpEndpoint& out, char* why, std::size_t why_size);

class UdpSender {
 public:
  UdpSender() = default;
  UdpSender(const UdpSender&) = delete;
  UdpSender& operator=(const UdpSender&) = delete;
  ~UdpSender() { close(); }

  bool open(const UdpEndpoint& to, char* why, std::size_t why_size);
  void close();
  bool isOpen() const { return fd_ >= 0; }

  enum class Result : std::uint8_t { kSent, kDropped, kFailed };
  // kDropped: buffer full or no listener (counted); kFailed: any other
  // error (errno kept, counted).
  Result send(const std::uint8_t* data, std::size_t size);

  std::uint64_t sent() const { return sent_; }
  std::uint64_t dropped() const { return dropped_; }
  std::uint64_t failed() const { return failed_; }
  int lastErrno() const { return last_errno_; }
  // The local port the kernel bound (0 when closed).
  std::uint16_t localPort() const;

 private:
  int fd_ = -1;
  std::uint64_t sent_ = 0, dropped_ = 0, failed_ = 0;
  int last_errno_ = 0;
};

}  // namespace dentibot::drivers
