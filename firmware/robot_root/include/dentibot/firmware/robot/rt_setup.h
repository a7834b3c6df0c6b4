// Real-time set-up of the controller process on the target (RT-PREEMPT):
// memory locked (mlockall), the stack pre-faulted, SCHED_FIFO at the
// configured priority, pinned to the configured CPU; and what the kernel
// says about itself (/sys/kernel/realtime, the clock source). A step the
// process may not take (no CAP_SYS_NICE, no CAP_IPC_LOCK, an RLIMIT) is
// reported with the reason; the configuration decides whether that refuses
// the run or lets it go on degraded.
#pragma once

#include <string>
#include <vector>

#include "dentibot/firmware/robot/robot_config.h"

namespace dentibot::firmware::robot {

struct RtReport {
  bool realtime_kernel = false;   // /sys/kernel/realtime reads 1
  std::string kernel;             // uname -r
  std::string clock_source;       // current_clocksource
  bool memory_locked = false;
  bool stack_prefaulted = false;
  bool scheduler_set = false;
  bool affinity_set = false;
  bool dma_latency_set = false;   // /dev/cpu_dma_latency held (the descriptor stays open)
  std::vector<std::string> warnings;  // each names the step and the reason
  bool refused = false;               // a step failed and the policy is "refuse"
};

// Applies the settings to the calling thread (and mlockall to the process).
RtReport applyRealtime(const RtSettings& settings);
// SCHED_FIFO at priority for the calling thread (0: leave it); false with why.
bool setThreadPriority(int priority, std::string& why);
void printRtReport(const RtReport& report, std::FILE* out);

}  // namespace dentibot::firmware::robot
