#include "dentibot/sim/sim_can.h"

namespace dentibot::sim {

hal::CanIoResult SimCanLink::End::send(const hal::CanFrame& frame) {
  const int dest = side_ == 0 ? 1 : 0;
  ++counters_.tx_frames;
  if (dest == 0 && link_.drop_to_host_) return hal::CanIoResult::kOk;  // lost on the wire
  Queue& q = link_.to_[static_cast<std::size_t>(dest)];
  End& receiver = dest == 0 ? link_.host_ : link_.device_;
  if (q.count == kCapacity) {
    ++receiver.counters_.rx_overflows;
    return hal::CanIoResult::kOk;
  }
  hal::CanFrame f = frame;
  f.stamp_ns = link_.clock_.now();
  q.frames[(q.head + q.count) % kCapacity] = f;
  ++q.count;
  return hal::CanIoResult::kOk;
}

hal::CanIoResult SimCanLink::End::receive(hal::CanFrame& frame, hal::TimeNs /*deadline_ns*/) {
  // Simulated time does not pass inside a call: an empty queue is a timeout.
  Queue& q = link_.to_[static_cast<std::size_t>(side_)];
  if (q.count == 0) return hal::CanIoResult::kTimeout;
  frame = q.frames[q.head];
  q.head = (q.head + 1) % kCapacity;
  --q.count;
  ++counters_.rx_frames;
  return hal::CanIoResult::kOk;
}

}  // namespace dentibot::sim
