// A byte-message channel: the Meca500's TCP text protocol, where every
// message is ASCII terminated by NUL. The transport frames messages; the
// codec (drivers/) parses "[CODE][payload]" replies and formats commands.
#pragma once

#include <cstddef>
#include <cstdint>

#include "dentibot/hal/sample_health.h"

namespace dentibot::hal {

enum class ChannelResult : std::uint8_t { kOk = 0, kTimeout, kClosed, kOverflow, kError };

class MessageChannel {
 public:
  virtual ~MessageChannel() = default;
  // Send one message (without terminator; the transport appends NUL).
  virtual ChannelResult send(const char* text, std::size_t length) = 0;
  // Receive one message into buffer (NUL-terminated on success), waiting at
  // most until deadline_ns. A message longer than capacity-1 is kOverflow.
  virtual ChannelResult receive(char* buffer, std::size_t capacity, std::size_t& length, TimeNs deadline_ns) = 0;
  virtual bool connected() const = 0;
  // Opens the connection again to the same peer, waiting at most timeout_ns;
  // false when the peer does not answer or the transport cannot reconnect.
  virtual bool reconnect(TimeNs timeout_ns) {
    (void)timeout_ns;
    return false;
  }
};

}  // namespace dentibot::hal
