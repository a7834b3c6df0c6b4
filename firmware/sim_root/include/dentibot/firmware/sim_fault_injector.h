// The fault campaign's seam: one fault of SimRunConfig::fault applied to the
// plant's devices at its time (and the two older scheduled faults, an open
// pot and a motion error), once per tick before the controller runs.
#pragma once

#include "dentibot/firmware/sim_run.h"
#include "dentibot/sim/plant.h"

namespace dentibot::firmware {

// The executive's view of the controller with a stall seam: the next run of
// one task takes 15 ms of the simulated clock, as when the CPU is taken away.
template <typename App>
struct StallingApp {
  App& app;
  sim::SimulatedClock& clock;
  bool stall_pending = false;
  TaskId stall_task = TaskId::kControl;
  void runTask(TaskId id, std::uint64_t tick, std::int64_t now_ns) {
    app.runTask(id, tick, now_ns);
    if (stall_pending && stall_task == id) {
      stall_pending = false;
      clock.sleepUntil(clock.now() + 15'000'000);
    }
  }
  void onTimingFaults(const TimingFaults& f) { app.onTimingFaults(f); }
  bool keepRunning() const { return app.keepRunning(); }
};

class SimFaultInjector {
 public:
  explicit SimFaultInjector(const SimRunConfig& config) : cfg_(config) {}
  // Applies what is due at the plant's time; stall: the executive seam.
  // frozen: the controller has frozen (the scheduled motion error stops).
  void apply(sim::Plant& plant, bool& stall, bool frozen);

 private:
  const SimRunConfig& cfg_;
  bool done_ = false;
};

}  // namespace dentibot::firmware
