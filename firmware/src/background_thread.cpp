#include "dentibot/firmware/background_thread.h"

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

namespace dentibot::firmware {

void leaveRealTime(int rt_cpu) {
  sched_param sp{};
  sp.sched_priority = 0;
  (void)pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
  const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
  if (rt_cpu >= 0 && cpus > 1) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (long c = 0; c < cpus && c < CPU_SETSIZE; ++c) {
      if (c != rt_cpu) CPU_SET(static_cast<int>(c), &set);
    }
    (void)pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  }
}

}  // namespace dentibot::firmware
