// CAN frame I/O (the ATI NETCANOEM board's bus). The frame mirrors Linux
// struct can_frame (11/29-bit id with the EFF/RTR/ERR flag bits in can_id,
// up to 8 data bytes) so drivers stay OS-free; the SocketCAN transport and
// the simulated bus convert 1:1.
#pragma once

#include <cstdint>

#include "dentibot/hal/sample_health.h"

namespace dentibot::hal {

struct CanFrame {
  static constexpr std::uint32_t kEffFlag = 0x80000000U;
  static constexpr std::uint32_t kRtrFlag = 0x40000000U;
  static constexpr std::uint32_t kErrFlag = 0x20000000U;
  static constexpr std::uint32_t kSffMask = 0x000007FFU;
  static constexpr std::uint32_t kEffMask = 0x1FFFFFFFU;

  std::uint32_t id = 0;  // with flag bits, as can_frame.can_id
  std::uint8_t len = 0;  // 0..8
  std::uint8_t data[8] = {};
  // When the transport received the frame, on the executive's monotonic
  // clock (hal/clock.h): the time every age is computed from.
  TimeNs stamp_ns = 0;
  // The kernel's own receive stamp where the transport has one
  // (SO_TIMESTAMPNS: wall-clock time, CLOCK_REALTIME), kept for diagnosis
  // only; 0 when absent. Never compared with the executive's clock.
  TimeNs device_stamp_ns = 0;
};

enum class CanIoResult : std::uint8_t { kOk = 0, kTimeout, kWouldBlock, kBusError, kClosed };

struct CanBusCounters {
  std::uint32_t tx_frames = 0;
  std::uint32_t rx_frames = 0;
  std::uint32_t rx_overflows = 0;  // SO_RXQ_OVFL
  std::uint32_t error_frames = 0;
  std::uint32_t tx_failures = 0;
  std::uint32_t reopens = 0;       // the interface went away and was opened again
};

class CanBus {
 public:
  virtual ~CanBus() = default;
  // Queue one frame; never blocks longer than the transport's write timeout.
  virtual CanIoResult send(const CanFrame& frame) = 0;
  // Next received frame, waiting at most until deadline_ns (0: do not wait).
  virtual CanIoResult receive(CanFrame& frame, TimeNs deadline_ns) = 0;
  virtual CanBusCounters counters() const = 0;
};

}  // namespace dentibot::hal
