// SocketCAN error frames (can_id with the ERR flag, DLC 8) decoded into named
// conditions, and the controller's bus state followed from them. Pure: the
// bit values are those of Linux <linux/can/error.h> (checked against that
// header where the transport includes it), written out here so that the
// codec stays OS-free and the bench monitor decodes captures with it too.
#pragma once

#include <cstdint>

#include "dentibot/hal/can_bus.h"

namespace dentibot::drivers::canerr {

// Error classes in can_id.
constexpr std::uint32_t kTxTimeout = 0x001, kLostArbitration = 0x002, kController = 0x004, kProtocol = 0x008,
                        kTransceiver = 0x010, kNoAck = 0x020, kBusOff = 0x040, kBusError = 0x080,
                        kRestarted = 0x100, kCounters = 0x200;
// (kBusOff above is the error class; the bus state is BusState::kOff.)
// Controller status in data[1].
constexpr std::uint8_t kRxOverflow = 0x01, kTxOverflow = 0x02, kRxWarning = 0x04, kTxWarning = 0x08,
                       kRxPassive = 0x10, kTxPassive = 0x20, kActive = 0x40;

enum class BusState : std::uint8_t { kErrorActive = 0, kErrorWarning, kErrorPassive, kOff };
const char* toString(BusState s);

struct ErrorFrameInfo {
  bool valid = false;             // an error frame (ERR flag set)
  std::uint32_t classes = 0;      // the class bits above
  std::uint8_t controller = 0;    // data[1]
  std::uint8_t protocol_type = 0, protocol_location = 0;  // data[2], data[3]
  std::uint8_t transceiver = 0;   // data[4]
  std::uint8_t lost_arbitration_bit = 0;  // data[0]
  bool have_counters = false;
  std::uint8_t tx_errors = 0, rx_errors = 0;  // data[6], data[7]
};

ErrorFrameInfo decode(const hal::CanFrame& frame);

// The bus state after this error frame, from the state before it.
BusState nextBusState(BusState before, const ErrorFrameInfo& info);

// A comma-separated list of the conditions in the frame ("bus-off",
// "controller: rx-passive,tx-warning", "lost-arbitration bit 3", ...) into
// out (always NUL-terminated); returns out.
const char* describe(const ErrorFrameInfo& info, char* out, std::size_t capacity);

}  // namespace dentibot::drivers::canerr
