// For the threads that serve the control loop from outside it (telemetry
// sender, black-box writer): a thread inherits its creator's real-time
// policy and CPU, and must not compete with the loop. Call first thing in
// the thread: SCHED_OTHER, and every CPU but the loop's (where there is
// another one). rt_cpu -1: the loop is not pinned.
#pragma once

namespace dentibot::firmware {

void leaveRealTime(int rt_cpu);

}  // namespace dentibot::firmware
