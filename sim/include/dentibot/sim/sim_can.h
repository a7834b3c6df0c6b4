// A simulated CAN segment with two nodes (the controller and one device):
// each side is a hal::CanBus; a frame sent on one side is received on the
// other, stamped with the time it was sent. Fixed-capacity queues; a full
// queue drops the frame and counts a receive overflow, as SO_RXQ_OVFL would.
#pragma once

#include <array>

#include "dentibot/hal/can_bus.h"
#include "dentibot/hal/clock.h"

namespace dentibot::sim {

class SimCanLink {
 public:
  static constexpr std::size_t kCapacity = 64;

  explicit SimCanLink(const hal::Clock& clock) : clock_(clock), host_(*this, 0), device_(*this, 1) {}

  hal::CanBus& hostSide() { return host_; }
  hal::CanBus& deviceSide() { return device_; }

  // Fault injection: drop every frame sent towards the host while set.
  void setDropToHost(bool drop) { drop_to_host_ = drop; }

 private:
  struct Queue {
    std::array<hal::CanFrame, kCapacity> frames{};
    std::size_t head = 0, count = 0;
  };
  class End final : public hal::CanBus {
   public:
    End(SimCanLink& link, int side) : link_(link), side_(side) {}
    hal::CanIoResult send(const hal::CanFrame& frame) override;
    hal::CanIoResult receive(hal::CanFrame& frame, hal::TimeNs deadline_ns) override;
    hal::CanBusCounters counters() const override { return counters_; }

   private:
    friend class SimCanLink;
    SimCanLink& link_;
    int side_;
    hal::CanBusCounters counters_;
  };

  const hal::Clock& clock_;
  std::array<Queue, 2> to_{};  // to_[0]: towards the host, to_[1]: towards the device
  End host_;
  End device_;
  bool drop_to_host_ = false;
};

}  // namespace dentibot::sim
