#include "dentibot/sim/sim_message_link.h"

#include <cstring>

namespace dentibot::sim {

hal::ChannelResult SimMessageLink::End::send(const char* text, std::size_t length) {
  if (!link_.connected_) return hal::ChannelResult::kClosed;
  if (length > kMaxMessage) return hal::ChannelResult::kOverflow;
  Queue& q = link_.to_[side_ == 0 ? 1u : 0u];
  if (q.count == kCapacity) return hal::ChannelResult::kTimeout;  // the peer is not reading
  const std::size_t slot = (q.head + q.count) % kCapacity;
  std::memcpy(q.text[slot].data(), text, length);
  q.length[slot] = length;
  ++q.count;
  return hal::ChannelResult::kOk;
}

hal::ChannelResult SimMessageLink::End::receive(char* buffer, std::size_t capacity, std::size_t& length,
                                                hal::TimeNs /*deadline_ns*/) {
  // Simulated time does not pass inside a call: an empty queue is a timeout.
  Queue& q = link_.to_[static_cast<std::size_t>(side_)];
  if (q.count == 0) return link_.connected_ ? hal::ChannelResult::kTimeout : hal::ChannelResult::kClosed;
  const std::size_t n = q.length[q.head];
  const std::size_t slot = q.head;
  q.head = (q.head + 1) % kCapacity;
  --q.count;
  if (n + 1 > capacity) return hal::ChannelResult::kOverflow;
  std::memcpy(buffer, q.text[slot].data(), n);
  buffer[n] = '\0';
  length = n;
  return hal::ChannelResult::kOk;
}

}  // namespace dentibot::sim
