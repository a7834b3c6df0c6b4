// The Meca500's control port as the robot serves it on a network, for the
// wire-level bench (dentibot-plant): a TCP listener; the first client is the
// robot's client, its messages framed by NUL (a newline accepted too,
// INTERFACES.md 1.2); a second client while one is connected is told
// "[3001]" and closed, as the robot does. Written on its own (no code of the
// drivers' TCP channel). Non-blocking: the plant's loop polls it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "dentibot/hal/message_channel.h"

namespace dentibot::sim::wire {

// One connected stream socket as a hal::MessageChannel (never blocks: a
// receive with nothing complete is kTimeout).
class TextStreamChannel final : public hal::MessageChannel {
 public:
  static constexpr std::size_t kMaxMessage = 1024;

  TextStreamChannel() = default;
  TextStreamChannel(const TextStreamChannel&) = delete;
  TextStreamChannel& operator=(const TextStreamChannel&) = delete;
  ~TextStreamChannel() override { close(); }

  void adopt(int fd);  // a connected, non-blocking socket
  void close();
  hal::ChannelResult send(const char* text, std::size_t length) override;
  hal::ChannelResult receive(char* buffer, std::size_t capacity, std::size_t& length, hal::TimeNs deadline_ns) override;
  bool connected() const override { return fd_ >= 0 && !peer_closed_; }
  // Fault seam: bytes written as they are, no framing (garbage, a message
  // longer than any the robot sends). False when not all could be sent.
  bool sendRaw(const void* bytes, std::size_t n);
  int fd() const { return fd_; }
  std::uint64_t bytesReceived() const { return bytes_in_; }

 private:
  bool fill();  // reads what the socket has; false on EOF or error
  int fd_ = -1;
  bool peer_closed_ = false;
  std::array<char, 4 * kMaxMessage> in_{};
  std::size_t in_used_ = 0;
  bool discarding_ = false;  // inside an over-long message: drop up to its terminator
  std::uint64_t bytes_in_ = 0;
};

class RobotControlPort {
 public:
  RobotControlPort() = default;
  RobotControlPort(const RobotControlPort&) = delete;
  RobotControlPort& operator=(const RobotControlPort&) = delete;
  ~RobotControlPort();

  // Listens on address:port (port 0: any; port() says which).
  bool listen(const char* address, std::uint16_t port, char* why, std::size_t why_size);
  std::uint16_t port() const { return port_; }
  // Accepts waiting connections: the first becomes the client, the others
  // are refused. True when a new client was taken this call.
  bool poll();
  bool hasClient() const { return client_.connected(); }
  TextStreamChannel& client() { return client_; }
  // Drops the client (the robot's network went away: fault injection).
  void dropClient() { client_.close(); }
  std::uint32_t clientsServed() const { return served_; }
  std::uint32_t clientsRefused() const { return refused_; }

 private:
  int listen_fd_ = -1;
  std::uint16_t port_ = 0;
  TextStreamChannel client_;
  std::uint32_t served_ = 0, refused_ = 0;
};

// The Meca500's monitoring port (10001 on the robot; INTERFACES.md 1.2):
// several clients at once, each sent the real-time monitoring stream the
// control connection configured (SetRealTimeMonitoring,
// SetMonitoringInterval). Output only: what a client sends is read and
// dropped. As a hal::MessageChannel it is what the emulator writes its
// monitoring cycle to; a client that does not keep up, or has gone, is
// closed and the others go on.
class MonitoringPort final : public hal::MessageChannel {
 public:
  static constexpr std::size_t kMaxClients = 8;

  MonitoringPort() = default;
  MonitoringPort(const MonitoringPort&) = delete;
  MonitoringPort& operator=(const MonitoringPort&) = delete;
  ~MonitoringPort() override;

  bool listen(const char* address, std::uint16_t port, char* why, std::size_t why_size);
  std::uint16_t port() const { return port_; }
  // Accepts waiting clients (beyond kMaxClients: closed), drains and drops
  // what they sent, closes those that went away. New clients this call.
  std::uint32_t poll();
  std::size_t clientCount() const { return count_; }
  std::uint32_t clientsServed() const { return served_; }

  // To every client (NUL-terminated).
  hal::ChannelResult send(const char* text, std::size_t length) override;
  hal::ChannelResult receive(char*, std::size_t, std::size_t& length, hal::TimeNs) override {
    length = 0;
    return hal::ChannelResult::kTimeout;
  }
  bool connected() const override { return listen_fd_ >= 0; }

 private:
  void remove(std::size_t i);
  int listen_fd_ = -1;
  std::uint16_t port_ = 0;
  std::array<int, kMaxClients> clients_{};
  std::size_t count_ = 0;
  std::uint32_t served_ = 0;
};

}  // namespace dentibot::sim::wire
