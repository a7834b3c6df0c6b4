// The endodontic handpiece motor, a CiA 402 drive in profile velocity mode:
// the driver walks the power state machine (controlword/statusword) and
// writes the target velocity; the HAL carries both the device-profile words
// and the engineering values.
#pragma once

#include <cstdint>

#include "dentibot/hal/sample_health.h"

namespace dentibot::hal {

// CiA 402 power states decoded from the statusword.
enum class Cia402State : std::uint8_t {
  kNotReadyToSwitchOn,
  kSwitchOnDisabled,
  kReadyToSwitchOn,
  kSwitchedOn,
  kOperationEnabled,
  kQuickStopActive,
  kFaultReactionActive,
  kFault,
  kUnknown,
};
const char* toString(Cia402State state);
// Statusword bits 0-3, 5, 6 -> state (CiA 402, table of the power state machine).
Cia402State decodeCia402State(std::uint16_t statusword);

enum class SpinDirection : std::int8_t { kReverse = -1, kStopped = 0, kForward = 1 };

struct HandpieceCommand {
  double speed_rpm = 0.0;  // >= 0
  SpinDirection direction = SpinDirection::kStopped;
};

struct HandpieceState {
  std::uint16_t statusword = 0;
  Cia402State state = Cia402State::kUnknown;
  double speed_rpm = 0.0;       // signed, measured
  double motor_current_a = 0.0; // torque proxy (drives that report current)
  double torque_nm = 0.0;       // signed, at the file, from the drive's actual torque
  std::uint16_t last_emergency_code = 0;  // CiA 301 EMCY error code, 0: none
  SampleHealth health;
};

class HandpieceMotor {
 public:
  virtual ~HandpieceMotor() = default;
  virtual bool command(const HandpieceCommand& cmd) = 0;
  virtual bool read(HandpieceState& state) = 0;
};

}  // namespace dentibot::hal
