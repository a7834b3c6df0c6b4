// The dentist's inputs (foot switch and buttons; Linux evdev on the robot):
// raw key events are mapped to procedure events by configuration.
#pragma once

#include <cstdint>

#include "dentibot/hal/sample_health.h"

namespace dentibot::hal {

// As struct input_event: type (EV_KEY = 1), code (KEY_*), value (1 press, 0 release, 2 repeat).
struct RawInputEvent {
  std::uint16_t type = 0;
  std::uint16_t code = 0;
  std::int32_t value = 0;
  TimeNs stamp_ns = 0;
};

enum class OperatorEvent : std::uint8_t {
  kNone = 0,
  kStart,         // handpiece positioned and PTM connected
  kApexReached,
  kFlushNeeded,
  kStop,
  kResume,        // resume from HRC-and-wait
  kFileChange,    // with file_size
  kEndTreatment,
  kAcknowledge,   // the dentist acknowledges a FREEZE (then hand-guides the arm)
};
const char* toString(OperatorEvent event);

// The key of each event in a configuration's foot-switch bindings
// ([devices.foot_switch] start = "KEY_A", ...): the robot's parser and the
// wire-level bench read the same names.
struct OperatorEventKey {
  const char* key;
  OperatorEvent event;
};
inline constexpr OperatorEventKey kOperatorEventKeys[] = {
    {"start", OperatorEvent::kStart},          {"apex_reached", OperatorEvent::kApexReached},
    {"flush", OperatorEvent::kFlushNeeded},    {"stop", OperatorEvent::kStop},
    {"resume", OperatorEvent::kResume},        {"file_change", OperatorEvent::kFileChange},
    {"end_treatment", OperatorEvent::kEndTreatment}, {"acknowledge", OperatorEvent::kAcknowledge},
};

struct OperatorInputSample {
  OperatorEvent event = OperatorEvent::kNone;
  std::uint8_t file_size = 0;   // ISO size of the new file with kFileChange
  bool dead_man_pressed = false;
  SampleHealth health;
};

class OperatorInput {
 public:
  virtual ~OperatorInput() = default;
  // Next pending event (kNone when there is none); non-blocking.
  virtual bool poll(OperatorInputSample& sample) = 0;
};

}  // namespace dentibot::hal
