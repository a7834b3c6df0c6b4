#include "dentibot/drivers/can_error_frame.h"

#include <cstdio>

namespace dentibot::drivers::canerr {

const char* toString(BusState s) {
  switch (s) {
    case BusState::kErrorActive: return "error-active";
    case BusState::kErrorWarning: return "error-warning";
    case BusState::kErrorPassive: return "error-passive";
    case BusState::kOff: return "bus-off";
  }
  return "unknown";
}

ErrorFrameInfo decode(const hal::CanFrame& f) {
  ErrorFrameInfo e;
  if ((f.id & hal::CanFrame::kErrFlag) == 0) return e;
  e.valid = true;
  e.classes = f.id & hal::CanFrame::kEffMask & 0x3FFU;
  const auto byte = [&](int i) -> std::uint8_t { return i < f.len ? f.data[i] : 0; };
  e.lost_arbitration_bit = byte(0);
  e.controller = byte(1);
  e.protocol_type = byte(2);
  e.protocol_location = byte(3);
  e.transceiver = byte(4);
  e.have_counters = (e.classes & kCounters) != 0;
  e.tx_errors = byte(6);
  e.rx_errors = byte(7);
  return e;
}

BusState nextBusState(BusState before, const ErrorFrameInfo& e) {
  if (!e.valid) return before;
  if ((e.classes & kBusOff) != 0) return BusState::kOff;
  if ((e.classes & kRestarted) != 0) return BusState::kErrorActive;
  if ((e.classes & kController) != 0) {
    if ((e.controller & (kRxPassive | kTxPassive)) != 0) return BusState::kErrorPassive;
    if ((e.controller & (kRxWarning | kTxWarning)) != 0) return BusState::kErrorWarning;
    if ((e.controller & kActive) != 0) return BusState::kErrorActive;
  }
  return before;
}

const char* describe(const ErrorFrameInfo& e, char* out, std::size_t capacity) {
  if (capacity == 0) return out;
  out[0] = '\0';
  std::size_t n = 0;
  const auto add = [&](const char* text) {
    if (n >= capacity) return;
    const int w = std::snprintf(out + n, capacity - n, "%s%s", n == 0 ? "" : ",", text);
    if (w > 0) n += static_cast<std::size_t>(w);
  };
  if (!e.valid) {
    add("not an error frame");
    return out;
  }
  char buf[48];
  if (e.classes & kTxTimeout) add("tx-timeout");
  if (e.classes & kLostArbitration) {
    std::snprintf(buf, sizeof buf, "lost-arbitration bit %u", unsigned(e.lost_arbitration_bit));
    add(buf);
  }
  if (e.classes & kController) {
    add("controller");
    if (e.controller & kRxOverflow) add("rx-overflow");
    if (e.controller & kTxOverflow) add("tx-overflow");
    if (e.controller & kRxWarning) add("rx-warning");
    if (e.controller & kTxWarning) add("tx-warning");
    if (e.controller & kRxPassive) add("rx-passive");
    if (e.controller & kTxPassive) add("tx-passive");
    if (e.controller & kActive) add("back-to-error-active");
  }
  if (e.classes & kProtocol) {
    std::snprintf(buf, sizeof buf, "protocol type 0x%02X location 0x%02X", unsigned(e.protocol_type),
                  unsigned(e.protocol_location));
    add(buf);
  }
  if (e.classes & kTransceiver) {
    std::snprintf(buf, sizeof buf, "transceiver 0x%02X", unsigned(e.transceiver));
    add(buf);
  }
  if (e.classes & kNoAck) add("no-ack");
  if (e.classes & kBusOff) add("bus-off");
  if (e.classes & kBusError) add("bus-error");
  if (e.classes & kRestarted) add("restarted");
  if (e.have_counters) {
    std::snprintf(buf, sizeof buf, "tec %u rec %u", unsigned(e.tx_errors), unsigned(e.rx_errors));
    add(buf);
  }
  return out;
}

}  // namespace dentibot::drivers::canerr
