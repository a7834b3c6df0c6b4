// Time source of the executive. On the robot: CLOCK_MONOTONIC with absolute
// clock_nanosleep; in simulation the simulator owns time and advances the
// plant to the wake-up time (sleepUntil returns when the plant got there).
#pragma once

#include "dentibot/hal/sample_health.h"

namespace dentibot::hal {

class Clock {
 public:
  virtual ~Clock() = default;
  // Current time, ns since an arbitrary fixed origin.
  virtual TimeNs now() const = 0;
  // Block until now() >= wake_ns. Returns false when interrupted (shutdown).
  virtual bool sleepUntil(TimeNs wake_ns) = 0;
};

}  // namespace dentibot::hal
