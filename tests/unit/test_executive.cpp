// The cyclic executive on a clock moved by hand: the task table's order and
// divider, timing faults reported to the application, and what happens to
// the deadlines after a stall (late by less than a period: the next tick at
// once; further behind: the passed deadlines skipped, never run back to back).
#include <gtest/gtest.h>

#include <vector>

#include "dentibot/firmware/executive.h"
#include "manual_clock.h"

using namespace dentibot::firmware;
using dentibot::test_support::ManualClock;

namespace {
struct RecordingApp {
  RecordingApp(ManualClock& c, std::uint64_t stall_at = ~0ULL, std::int64_t stall_for = 0)
      : clock(c), stall_tick(stall_at), stall_ns(stall_for) {}
  ManualClock& clock;
  std::vector<std::int64_t> starts;  // clock at each sample task
  std::vector<TaskId> order;
  std::vector<TimingFaults> faults;
  std::uint64_t stall_tick;
  std::int64_t stall_ns;
  void runTask(TaskId id, std::uint64_t tick, std::int64_t now) {
    if (tick == 0) order.push_back(id);
    if (id == TaskId::kSample) starts.push_back(now);
    if (id == TaskId::kControl && tick == stall_tick) clock.t += stall_ns;
  }
  void onTimingFaults(const TimingFaults& f) { faults.push_back(f); }
  bool keepRunning() const { return true; }
};
}  // namespace

TEST(CyclicExecutive, RunsTheTableInOrderWithTheOuterLoopEveryFifthTick) {
  ManualClock clock;
  RecordingApp app(clock);
  CyclicExecutive exec(clock, ExecutiveConfig{});
  exec.run(app, 10);
  const std::vector<TaskId> want{TaskId::kSample, TaskId::kEstimate, TaskId::kSupervise, TaskId::kProcedure,
                                 TaskId::kDecide, TaskId::kControl,  TaskId::kActuate,   TaskId::kPublish};
  EXPECT_EQ(app.order, want);
  EXPECT_EQ(exec.stats().tasks[static_cast<std::size_t>(TaskId::kDecide)].runs, 2u);  // ticks 0 and 5
  EXPECT_EQ(exec.stats().tasks[static_cast<std::size_t>(TaskId::kControl)].runs, 10u);
  for (std::size_t k = 0; k < app.starts.size(); ++k) EXPECT_EQ(app.starts[k], static_cast<std::int64_t>(k) * 10'000'000);
}

TEST(CyclicExecutive, AShortOverrunRunsTheNextTickLateAndALongOneSkipsDeadlines) {
  {
    ManualClock clock;
    RecordingApp app(clock, 3, 15'000'000);  // tick 3 takes 15 ms
    CyclicExecutive exec(clock, ExecutiveConfig{});
    exec.run(app, 6);
    EXPECT_TRUE(app.faults[3].tick_overrun && app.faults[3].task_overrun);
    EXPECT_EQ(app.starts[4], 45'000'000);  // due at 40 ms, 5 ms late: at once
    EXPECT_EQ(app.starts[5], 50'000'000);  // back on the grid
    EXPECT_EQ(exec.stats().skipped, 0u);
    EXPECT_EQ(app.faults[4].wake_latency_ns, 5'000'000);
  }
  {
    ManualClock clock;
    RecordingApp app(clock, 3, 37'000'000);  // tick 3 takes 37 ms: 67 ms on the clock
    CyclicExecutive exec(clock, ExecutiveConfig{});
    exec.run(app, 6);
    EXPECT_EQ(exec.stats().skipped, 2u);    // 40 and 50 ms passed over
    EXPECT_EQ(app.starts[4], 67'000'000);   // the 60 ms deadline, 7 ms late
    EXPECT_EQ(app.starts[5], 70'000'000);   // then on the grid: no two ticks back to back
    EXPECT_EQ(exec.stats().tick_overruns, 1u);
  }
}
