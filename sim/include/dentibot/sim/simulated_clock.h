// hal::Clock owned by the simulator: time stands still while the controller
// computes; sleepUntil(t) advances the plant (in its own finer steps) to t
// and then sets the time to t. Deterministic and faster than real time.
#pragma once

#include "dentibot/hal/clock.h"

namespace dentibot::sim {

// What the simulated clock advances.
class Steppable {
 public:
  virtual ~Steppable() = default;
  virtual void advanceTo(hal::TimeNs t_ns) = 0;
};

class SimulatedClock final : public hal::Clock {
 public:
  explicit SimulatedClock(Steppable& plant, hal::TimeNs start_ns = 0) : plant_(plant), now_(start_ns) {}
  hal::TimeNs now() const override { return now_; }
  bool sleepUntil(hal::TimeNs wake_ns) override {
    if (wake_ns > now_) {
      plant_.advanceTo(wake_ns);
      now_ = wake_ns;
    }
    return true;
  }

 private:
  Steppable& plant_;
  hal::TimeNs now_;
};

}  // namespace dentibot::sim
