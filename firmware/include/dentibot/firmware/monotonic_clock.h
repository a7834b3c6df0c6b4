// hal::Clock on the target: CLOCK_MONOTONIC, absolute clock_nanosleep
// (no drift accumulates from the sleep's own latency).
#pragma once

#include "dentibot/hal/clock.h"

namespace dentibot::firmware {

class MonotonicClock final : public hal::Clock {
 public:
  hal::TimeNs now() const override;
  bool sleepUntil(hal::TimeNs wake_ns) override;
};

}  // namespace dentibot::firmware
