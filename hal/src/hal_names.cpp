#include "dentibot/hal/handpiece_motor.h"
#include "dentibot/hal/operator_input.h"
#include "dentibot/hal/sample_health.h"

namespace dentibot::hal {

const char* toString(DeviceStatus s) {
  switch (s) {
    case DeviceStatus::kOk: return "ok";
    case DeviceStatus::kNoData: return "no-data";
    case DeviceStatus::kStale: return "stale";
    case DeviceStatus::kDeviceError: return "device-error";
    case DeviceStatus::kTransportError: return "transport-error";
    case DeviceStatus::kInvalid: return "invalid";
    case DeviceStatus::kNotStarted: return "not-started";
  }
  return "unknown";
}

const char* toString(Cia402State s) {
  switch (s) {
    case Cia402State::kNotReadyToSwitchOn: return "not-ready-to-switch-on";
    case Cia402State::kSwitchOnDisabled: return "switch-on-disabled";
    case Cia402State::kReadyToSwitchOn: return "ready-to-switch-on";
    case Cia402State::kSwitchedOn: return "switched-on";
    case Cia402State::kOperationEnabled: return "operation-enabled";
    case Cia402State::kQuickStopActive: return "quick-stop-active";
    case Cia402State::kFaultReactionActive: return "fault-reaction-active";
    case Cia402State::kFault: return "fault";
    case Cia402State::kUnknown: return "unknown";
  }
  return "unknown";
}

Cia402State decodeCia402State(std::uint16_t sw) {
  // Bits: 0 ready to switch on, 1 switched on, 2 operation enabled, 3 fault,
  // 5 quick stop, 6 switch on disabled.
  if ((sw & 0x004F) == 0x0000) return Cia402State::kNotReadyToSwitchOn;
  if ((sw & 0x004F) == 0x0040) return Cia402State::kSwitchOnDisabled;
  if ((sw & 0x006F) == 0x0021) return Cia402State::kReadyToSwitchOn;
  if ((sw & 0x006F) == 0x0023) return Cia402State::kSwitchedOn;
  if ((sw & 0x006F) == 0x0027) return Cia402State::kOperationEnabled;
  if ((sw & 0x006F) == 0x0007) return Cia402State::kQuickStopActive;
  if ((sw & 0x004F) == 0x000F) return Cia402State::kFaultReactionActive;
  if ((sw & 0x004F) == 0x0008) return Cia402State::kFault;
  return Cia402State::kUnknown;
}

const char* toString(OperatorEvent e) {
  switch (e) {
    case OperatorEvent::kNone: return "none";
    case OperatorEvent::kStart: return "start";
    case OperatorEvent::kApexReached: return "apex-reached";
    case OperatorEvent::kFlushNeeded: return "flush-needed";
    case OperatorEvent::kStop: return "stop";
    case OperatorEvent::kResume: return "resume";
    case OperatorEvent::kFileChange: return "file-change";
    case OperatorEvent::kEndTreatment: return "end-treatment";
    case OperatorEvent::kAcknowledge: return "acknowledge";
  }
  return "unknown";
}

}  // namespace dentibot::hal
