// The fault campaign's seam: one fault of SimRunConfig::fault applied to the
// plant's devices at its time (and the two older scheduled faults, an open
// pot and a motion error), once per tick before the controller runs.
#pragma once

#include "dentibot/firmware/sim_run.h"
#include "dentibot/sim/plant.h"

namespace dentibot::firmware {

// A stall of the control task, as when the CPU is taken away: the next
// `ticks` runs of the task each take `ns` more of the simulated clock.
struct TaskStall {
  int ticks = 0;
  std::int64_t ns = 0;
};

// The stall of the executive-overrun fault for its channel (0..5): one
// single stall the timing policy tolerates (15 ms, within the 20 ms
// lateness bound), three that freeze at once (35, 60 and 150 ms), and two
// persistent ones (15 ms and 5 ms on every tick for 1 s) that freeze on
// their third tick (docs/timing-faults.md).
TaskStall executiveOverrunStall(int channel);

// The canal obstruction's torque ramp for its channel (0..7), N*m/s: 0.05,
// 0.10, 0.12 (the fastest the torque threshold stops below S2, whatever the
// cutting torque does), 0.15, 0.20, 0.23 (the fastest the predictive
// trigger, the default, stops while the cutting torque does not fall), and
// 0.30 and 0.40 past both bounds (docs/obstruction.md).
constexpr int kObstructionRampCount = 8;
double obstructionRamp(int channel);

// How many channels a fault class draws from: the obstruction's ramps, six
// for every other class (the six strings, the stalls, the fracture loads).
int faultChannelCount(FaultClass fault);

// The file fracture's least cutting torque for its channel (0..5), N*m: the
// file breaks the next time it cuts forward under more than this: 0.5, 1,
// 1.5, 2, 2.5 or 3 mN*m (a fatigued file fails at any load; the smaller the
// load, the smaller the collapse the supervisor has to see; the first is
// below what it looks for, docs/fracture.md).
double fractureLoad(int channel);

// The executive's view of the controller with a stall seam.
template <typename App>
struct StallingApp {
  App& app;
  sim::SimulatedClock& clock;
  TaskStall stall{};
  TaskId stall_task = TaskId::kControl;
  void runTask(TaskId id, std::uint64_t tick, std::int64_t now_ns) {
    app.runTask(id, tick, now_ns);
    if (stall.ticks > 0 && stall_task == id) {
      --stall.ticks;
      clock.sleepUntil(clock.now() + stall.ns);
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
  void apply(sim::Plant& plant, TaskStall& stall, bool frozen);

 private:
  const SimRunConfig& cfg_;
  bool done_ = false;
  bool ledge_done_ = false;
};

}  // namespace dentibot::firmware
