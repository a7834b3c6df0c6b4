#include "dentibot/firmware/robot/rt_setup.h"

#include <pthread.h>
#include <sched.h>
#include <alloca.h>
#include <sys/mman.h>
#include <fcntl.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace dentibot::firmware::robot {

namespace {

std::string readLine(const char* path) {
  std::FILE* f = std::fopen(path, "r");
  if (f == nullptr) return {};
  char buf[128] = {};
  const bool ok = std::fgets(buf, sizeof buf, f) != nullptr;
  std::fclose(f);
  if (!ok) return {};
  std::string s(buf);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// Touches the stack pages below the caller once, so that the loop never
// takes a page fault on them (memory locked: they stay).
__attribute__((noinline)) void prefaultStack(std::size_t bytes) {
  if (bytes > (8U << 20)) bytes = 8U << 20;
  volatile unsigned char* p = static_cast<unsigned char*>(alloca(bytes));
  for (std::size_t i = 0; i < bytes; i += 4096) p[i] = 0;
}

}  // namespace

bool setThreadPriority(int priority, std::string& why) {
  if (priority <= 0) return true;
  sched_param sp{};
  sp.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  if (rc != 0) {
    why = "SCHED_FIFO priority " + std::to_string(priority) + ": " + std::strerror(rc) +
          " (needs CAP_SYS_NICE or an rtprio limit, docs/target.md)";
    return false;
  }
  return true;
}

RtReport applyRealtime(const RtSettings& s) {
  RtReport r;
  r.realtime_kernel = readLine("/sys/kernel/realtime") == "1";
  utsname u{};
  if (uname(&u) == 0) r.kernel = u.release;
  r.clock_source = readLine("/sys/devices/system/clocksource/clocksource0/current_clocksource");
  if (!r.realtime_kernel) r.warnings.push_back("kernel " + r.kernel + " is not PREEMPT_RT (/sys/kernel/realtime absent or 0)");
  bool failed = false;
  if (s.lock_memory) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      r.memory_locked = true;
    } else {
      r.warnings.push_back(std::string("mlockall: ") + std::strerror(errno) +
                           " (needs CAP_IPC_LOCK or a memlock limit, docs/target.md)");
      failed = true;
    }
  }
  if (s.stack_prefault_bytes > 0) {
    prefaultStack(s.stack_prefault_bytes);
    r.stack_prefaulted = true;
  }
  std::string why;
  if (s.priority > 0) {
    if (setThreadPriority(s.priority, why)) {
      r.scheduler_set = true;
    } else {
      r.warnings.push_back(why);
      failed = true;
    }
  }
  if (s.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(s.cpu, &set);
    const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    if (rc == 0) {
      r.affinity_set = true;
    } else {
      r.warnings.push_back("CPU affinity to CPU " + std::to_string(s.cpu) + ": " + std::strerror(rc));
      failed = true;
    }
  }
  if (s.cpu_dma_latency_us >= 0) {
    // As cyclictest does: the request holds while the descriptor is open
    // (for the process's life, deliberately never closed).
    const int fd = ::open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
    const std::int32_t us = s.cpu_dma_latency_us;
    if (fd >= 0 && ::write(fd, &us, sizeof us) == static_cast<ssize_t>(sizeof us)) {
      r.dma_latency_set = true;
    } else {
      r.warnings.push_back(std::string("/dev/cpu_dma_latency: ") + std::strerror(errno) +
                           " (deep C-states stay allowed: longer wake-ups)");
      if (fd >= 0) ::close(fd);
    }
  }
  r.refused = failed && s.on_failure == RtFailurePolicy::kRefuse;
  return r;
}

void printRtReport(const RtReport& r, std::FILE* out) {
  std::fprintf(out, "real-time set-up: kernel %s (%s), clock source %s; memory %s, stack %s, SCHED_FIFO %s, affinity %s, "
                    "cpu_dma_latency %s\n",
               r.kernel.c_str(), r.realtime_kernel ? "PREEMPT_RT" : "not PREEMPT_RT",
               r.clock_source.empty() ? "unknown" : r.clock_source.c_str(), r.memory_locked ? "locked" : "not locked",
               r.stack_prefaulted ? "pre-faulted" : "not pre-faulted", r.scheduler_set ? "set" : "not set",
               r.affinity_set ? "set" : "not set", r.dma_latency_set ? "held" : "not held");
  for (const std::string& w : r.warnings) std::fprintf(out, "  warning: %s\n", w.c_str());
}

}  // namespace dentibot::firmware::robot
