// A simulated TCP connection carrying NUL-framed text messages between the
// controller and a device emulator: each side is a hal::MessageChannel; a
// message sent on one side is received on the other, in order. Fixed-size
// queues of fixed-size messages (no heap); a full queue refuses the send as
// a full socket buffer would block it. Fault injection: disconnect() closes
// both ends.
#pragma once

#include <array>
#include <cstddef>

#include "dentibot/hal/message_channel.h"

namespace dentibot::sim {

class SimMessageLink {
 public:
  static constexpr std::size_t kCapacity = 64;       // messages per direction
  static constexpr std::size_t kMaxMessage = 256;    // bytes, without the NUL

  SimMessageLink() : host_(*this, 0), device_(*this, 1) {}

  hal::MessageChannel& hostSide() { return host_; }
  hal::MessageChannel& deviceSide() { return device_; }
  void disconnect() { connected_ = false; }
  bool isConnected() const { return connected_; }

 private:
  struct Queue {
    std::array<std::array<char, kMaxMessage>, kCapacity> text{};
    std::array<std::size_t, kCapacity> length{};
    std::size_t head = 0, count = 0;
  };
  class End final : public hal::MessageChannel {
   public:
    End(SimMessageLink& link, int side) : link_(link), side_(side) {}
    hal::ChannelResult send(const char* text, std::size_t length) override;
    hal::ChannelResult receive(char* buffer, std::size_t capacity, std::size_t& length,
                               hal::TimeNs deadline_ns) override;
    bool connected() const override { return link_.connected_; }

   private:
    SimMessageLink& link_;
    int side_;
  };

  std::array<Queue, 2> to_{};  // to_[0]: towards the host, to_[1]: towards the device
  End host_;
  End device_;
  bool connected_ = true;
};

}  // namespace dentibot::sim
