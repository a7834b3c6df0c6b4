// The independent watchdog of the robot's control loop: its own thread, at a
// priority above the loop's, wakes every executive period and forces the
// safe state once when the executive has not ticked for missed_ticks
// periods (a stalled or starved loop), or at once when asked to (a second
// SIGINT/SIGTERM). The safe-state action owns its own descriptors (it must
// not touch the loop's device objects); the Meca500's velocity timeout
// stops the arm once the loop's velocity commands cease.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

#include "dentibot/hal/sample_health.h"

namespace dentibot::firmware::robot {

class SafeStateAction {
 public:
  virtual ~SafeStateAction() = default;
  // Called from the watchdog's thread; must be safe against the loop.
  virtual void forceSafe() = 0;
};

class Watchdog {
 public:
  Watchdog() = default;
  ~Watchdog() { stop(); }
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

  // Starts the thread; with priority > 0 at SCHED_FIFO (a failure to get it
  // is reported in why and the thread runs at the normal priority).
  bool start(hal::TimeNs period_ns, int missed_ticks, int priority, SafeStateAction& action, std::string& why);
  void stop();
  // The executive's heartbeat, once per tick.
  void kick() { beats_.fetch_add(1, std::memory_order_relaxed); }
  // Force the safe state now (async-signal-safe: one atomic store).
  void requestSafeStop() { safe_stop_requested_.store(true, std::memory_order_relaxed); }
  bool tripped() const { return tripped_.load(std::memory_order_acquire); }
  // Why it tripped: "stall" or "request".
  const char* reason() const { return reason_.load(std::memory_order_acquire); }
  // Longest stretch without a tick it has seen, in periods.
  int worstMissedTicks() const { return worst_missed_.load(std::memory_order_relaxed); }

 private:
  void run();
  void trip(const char* why);

  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> beats_{0};
  std::atomic<bool> safe_stop_requested_{false};
  std::atomic<bool> tripped_{false};
  std::atomic<const char*> reason_{""};
  std::atomic<int> worst_missed_{0};
  hal::TimeNs period_ns_ = 10'000'000;
  int missed_ticks_ = 5;
  SafeStateAction* action_ = nullptr;
};

}  // namespace dentibot::firmware::robot
