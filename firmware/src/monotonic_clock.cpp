#include "dentibot/firmware/monotonic_clock.h"

#include <cerrno>
#include <ctime>

namespace dentibot::firmware {

hal::TimeNs MonotonicClock::now() const {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<hal::TimeNs>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

bool MonotonicClock::sleepUntil(hal::TimeNs wake_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(wake_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(wake_ns % 1'000'000'000);
  for (;;) {
    const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    if (rc == 0) return true;
    if (rc != EINTR) return false;
  }
}

}  // namespace dentibot::firmware
