// hal::MessageChannel over a TCP socket (Linux): the Meca500's control port
// on the robot, the emulator's port in the driver tests. Messages are framed
// by a NUL byte (a received newline ends a message too, as the robot accepts
// it on commands); send() appends the NUL. Non-blocking: send() queues into
// a fixed transmit buffer and flushes what the socket takes, receive() waits
// with poll() at most until its deadline on CLOCK_MONOTONIC (the clock of
// firmware's MonotonicClock). No heap after construction; no exceptions.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "dentibot/hal/message_channel.h"

namespace dentibot::drivers {

class TcpMessageChannel final : public hal::MessageChannel {
 public:
  static constexpr std::size_t kBufferSize = 4096;

  TcpMessageChannel() = default;
  explicit TcpMessageChannel(int connected_fd);  // adopts the socket
  ~TcpMessageChannel() override;
  TcpMessageChannel(const TcpMessageChannel&) = delete;
  TcpMessageChannel& operator=(const TcpMessageChannel&) = delete;

  // IPv4 dotted address and port; waits at most timeout_ns for the connection.
  bool connectTo(const char* ipv4, std::uint16_t port, hal::TimeNs timeout_ns);
  void close();

  hal::ChannelResult send(const char* text, std::size_t length) override;
  hal::ChannelResult receive(char* buffer, std::size_t capacity, std::size_t& length,
                             hal::TimeNs deadline_ns) override;
  bool connected() const override { return fd_ >= 0; }
  // To the endpoint of the last connectTo(); the buffers start afresh.
  bool reconnect(hal::TimeNs timeout_ns) override;

  std::uint32_t overflows() const { return overflows_; }

 private:
  bool flush();
  bool takeMessage(char* buffer, std::size_t capacity, std::size_t& length, hal::ChannelResult& result);

  int fd_ = -1;
  std::array<char, 16> peer_ip_{};
  std::uint16_t peer_port_ = 0;
  std::array<char, kBufferSize> rx_{};
  std::size_t rx_len_ = 0;
  bool discarding_ = false;  // inside a message too long for rx_: drop to its terminator
  std::array<char, kBufferSize> tx_{};
  std::size_t tx_len_ = 0;
  std::uint32_t overflows_ = 0;
};

// A listening TCP socket on an IPv4 address (port 0: the kernel picks one).
class TcpListener {
 public:
  TcpListener() = default;
  ~TcpListener();
  TcpListener(const TcpListener&) = delete;
  TcpListener& operator=(const TcpListener&) = delete;
  bool listenOn(const char* ipv4, std::uint16_t port);
  std::uint16_t port() const { return port_; }
  // A connected socket (adopt it with TcpMessageChannel), or -1 after timeout_ns.
  int accept(hal::TimeNs timeout_ns);

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

}  // namespace dentibot::drivers
