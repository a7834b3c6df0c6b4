#include "dentibot/firmware/robot/watchdog.h"

#include <pthread.h>
#include <sched.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace dentibot::firmware::robot {

bool Watchdog::start(hal::TimeNs period_ns, int missed_ticks, int priority, SafeStateAction& action, std::string& why) {
  stop();
  period_ns_ = period_ns;
  missed_ticks_ = missed_ticks;
  action_ = &action;
  tripped_.store(false);
  safe_stop_requested_.store(false);
  running_.store(true);
  thread_ = std::thread([this] { run(); });
  if (priority > 0) {
    sched_param sp{};
    sp.sched_priority = priority;
    const int rc = pthread_setschedparam(thread_.native_handle(), SCHED_FIFO, &sp);
    if (rc != 0) {
      why = "watchdog SCHED_FIFO priority " + std::to_string(priority) + ": " + std::strerror(rc);
      return false;
    }
  }
  return true;
}

void Watchdog::stop() {
  running_.store(false);
  if (thread_.joinable()) thread_.join();
}

void Watchdog::trip(const char* why) {
  if (tripped_.load()) return;
  reason_.store(why, std::memory_order_release);
  action_->forceSafe();
  tripped_.store(true, std::memory_order_release);
}

void Watchdog::run() {
  std::uint64_t last = beats_.load(std::memory_order_relaxed);
  int missed = 0;
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  while (running_.load(std::memory_order_relaxed)) {
    next.tv_nsec += period_ns_;
    while (next.tv_nsec >= 1'000'000'000) {
      next.tv_nsec -= 1'000'000'000;
      ++next.tv_sec;
    }
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) == EINTR) {
    }
    if (safe_stop_requested_.load(std::memory_order_relaxed)) trip("request");
    const std::uint64_t now = beats_.load(std::memory_order_relaxed);
    missed = now == last ? missed + 1 : 0;
    last = now;
    if (missed > worst_missed_.load(std::memory_order_relaxed)) worst_missed_.store(missed, std::memory_order_relaxed);
    if (missed >= missed_ticks_) trip("stall");
  }
}

}  // namespace dentibot::firmware::robot
