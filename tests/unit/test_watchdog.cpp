// The watchdog on its own thread: silent while the executive ticks, forcing
// the safe state once when the ticks stop (a stalled executive), or at once
// on request (the second signal). Bounds are generous: the test machine is
// shared and not real-time.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "dentibot/firmware/executive.h"
#include "dentibot/firmware/monotonic_clock.h"
#include "dentibot/firmware/robot/watchdog.h"

using dentibot::firmware::robot::SafeStateAction;
using dentibot::firmware::robot::Watchdog;

namespace {
struct CountingAction final : SafeStateAction {
  std::atomic<int> calls{0};
  std::chrono::steady_clock::time_point at;
  void forceSafe() override {
    at = std::chrono::steady_clock::now();
    calls.fetch_add(1);
  }
};
}  // namespace

TEST(Watchdog, ForcesTheSafeStateOnceWhenTheExecutiveStalls) {
  CountingAction action;
  Watchdog w;
  std::string why;
  w.start(10'000'000, 5, 0, action, why);
  // An executive ticking at 100 Hz for 0.3 s: no trip.
  auto stalled = std::chrono::steady_clock::now();
  for (int i = 0; i < 30; ++i) {
    stalled = std::chrono::steady_clock::now();  // the last beat
    w.kick();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_FALSE(w.tripped());
  EXPECT_EQ(action.calls.load(), 0);
  // The executive has stalled since its last beat.
  for (int i = 0; i < 100 && !w.tripped(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(w.tripped());
  EXPECT_STREQ(w.reason(), "stall");
  const double after_ms = std::chrono::duration<double, std::milli>(action.at - stalled).count();
  EXPECT_GE(after_ms, 35.0);   // not before 5 missed wake-ups: at least 4 periods after the last beat
  EXPECT_LE(after_ms, 400.0);  // and soon after them, on a loaded machine
  // Once only, even if the stall goes on.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(action.calls.load(), 1);
  w.stop();
}

TEST(Watchdog, ASafeStopRequestActsAtOnce) {
  CountingAction action;
  Watchdog w;
  std::string why;
  w.start(10'000'000, 50, 0, action, why);
  w.kick();
  w.requestSafeStop();
  for (int i = 0; i < 100 && !w.tripped(); ++i) {
    w.kick();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_TRUE(w.tripped());
  EXPECT_STREQ(w.reason(), "request");
  EXPECT_EQ(action.calls.load(), 1);
  w.stop();
}

// The real executive on CLOCK_MONOTONIC, its heartbeat wired as in the
// robot's root; one task blocks for 300 ms (a stalled control task).
TEST(Watchdog, TripsWhenATaskOfTheRealExecutiveBlocks) {
  CountingAction action;
  Watchdog w;
  std::string why;
  w.start(10'000'000, 5, 0, action, why);
  struct StallingApp {
    Watchdog& w;
    std::uint64_t ticks = 0;
    void runTask(dentibot::firmware::TaskId id, std::uint64_t tick, std::int64_t) {
      if (id == dentibot::firmware::TaskId::kControl && tick == 20) std::this_thread::sleep_for(std::chrono::milliseconds(300));
    }
    void onTimingFaults(const dentibot::firmware::TimingFaults&) {
      ++ticks;
      w.kick();
    }
    bool keepRunning() const { return ticks < 40; }
  } app{w};
  dentibot::firmware::MonotonicClock clock;
  dentibot::firmware::CyclicExecutive exec(clock, dentibot::firmware::ExecutiveConfig{});
  exec.run(app, 40);
  EXPECT_TRUE(w.tripped());
  EXPECT_EQ(action.calls.load(), 1);
  EXPECT_GE(w.worstMissedTicks(), 5);
  EXPECT_GE(exec.stats().tick_overruns, 1U);  // the executive saw it too
  w.stop();
}
