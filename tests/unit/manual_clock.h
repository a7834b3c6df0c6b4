// A clock the test moves by hand.
#pragma once

#include "dentibot/hal/clock.h"

namespace dentibot::test_support {

class ManualClock final : public hal::Clock {
 public:
  hal::TimeNs now() const override { return t; }
  bool sleepUntil(hal::TimeNs w) override {
    if (w > t) t = w;  // a deadline in the past returns at once; time never goes back
    return true;
  }
  hal::TimeNs t = 0;
};

}  // namespace dentibot::test_support
