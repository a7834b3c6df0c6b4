// The cyclic executive: a constexpr task table on the inner-loop tick. Per
// tick, in table order: sample -> estimate -> supervise -> procedure ->
// decide (every outer-loop divider-th tick) -> control -> actuate -> publish. Every task
// is timed with the injected clock; its maximum and its overruns of budget
// are counted, and a tick that overruns its period or wakes late (slip) is
// reported to the application as a fault for the supervisor, not a log line.
// Deadlines stay on the grid of the first one; deadlines more than a period
// past when a tick ends are skipped (counted), never run back to back.
//
// In simulation the clock is the simulator's: tasks take no simulated time
// and the run is deterministic. On the target the clock is CLOCK_MONOTONIC.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/hal/clock.h"

namespace dentibot::firmware {

enum class TaskId : std::uint8_t { kSample = 0, kEstimate, kSupervise, kProcedure, kDecide, kControl, kActuate, kPublish };
constexpr int kTaskCount = 8;

struct TaskSpec {
  TaskId id;
  const char* name;
  bool outer_loop;        // runs every outer_divider-th tick
  std::int64_t budget_ns; // per run
};

constexpr std::array<TaskSpec, kTaskCount> kTaskTable{{
    {TaskId::kSample, "sample", false, 1'000'000},
    {TaskId::kEstimate, "estimate", false, 1'000'000},
    {TaskId::kSupervise, "supervise", false, 200'000},
    {TaskId::kProcedure, "procedure", false, 200'000},
    {TaskId::kDecide, "decide", true, 500'000},
    {TaskId::kControl, "control", false, 500'000},
    {TaskId::kActuate, "actuate", false, 500'000},
    {TaskId::kPublish, "publish", false, 200'000},
}};

struct TaskStats {
  std::uint64_t runs = 0;
  std::int64_t last_ns = 0;
  std::int64_t max_ns = 0;
  std::uint32_t overruns = 0;  // runs over budget
};

struct ExecutiveStats {
  std::uint64_t ticks = 0;
  std::uint32_t tick_overruns = 0;  // tick work longer than the period
  std::uint32_t slips = 0;          // woke up later than one period after the deadline
  std::uint32_t skipped = 0;        // deadlines passed over after an overrun or a late wake-up
  std::int64_t max_tick_ns = 0;
  std::int64_t max_wake_latency_ns = 0;
  std::array<TaskStats, kTaskCount> tasks{};
};

// Timing faults of the last tick, handed to the application's supervisor.
struct TimingFaults {
  bool task_overrun = false;
  bool tick_overrun = false;
  bool slip = false;
  std::int64_t wake_latency_ns = 0;  // this tick's wake-up after its deadline (not a fault by itself)
  std::int64_t tick_work_ns = 0;     // this tick's tasks, start to end
  bool any() const { return task_overrun || tick_overrun || slip; }
};

struct ExecutiveConfig {
  std::int64_t period_ns = 10'000'000;  // 100 Hz
  int outer_divider = 5;                // 20 Hz outer loop at 100 Hz
};

// App must provide: void runTask(TaskId, std::uint64_t tick, std::int64_t now_ns);
// void onTimingFaults(const TimingFaults&); bool keepRunning() const.
class CyclicExecutive {
 public:
  CyclicExecutive(hal::Clock& clock, const ExecutiveConfig& config) : clock_(clock), config_(config) {}

  // Runs up to max_ticks more ticks; successive calls continue the same
  // schedule (the deadlines stay on the grid set by the first call).
  template <typename App>
  void run(App& app, std::uint64_t max_ticks) {
    if (!started_) {
      deadline_ = clock_.now();
      started_ = true;
    }
    for (std::uint64_t n = 0; n < max_ticks && app.keepRunning(); ++n) {
      const std::uint64_t k = stats_.ticks;
      const std::int64_t deadline = deadline_;
      if (!clock_.sleepUntil(deadline)) break;
      const std::int64_t start = clock_.now();
      TimingFaults faults;
      const std::int64_t latency = start - deadline;
      faults.wake_latency_ns = latency;
      if (latency > stats_.max_wake_latency_ns) stats_.max_wake_latency_ns = latency;
      if (latency > config_.period_ns) {
        faults.slip = true;
        ++stats_.slips;
      }
      for (const TaskSpec& t : kTaskTable) {
        if (t.outer_loop && k % static_cast<std::uint64_t>(config_.outer_divider) != 0) continue;
        const std::int64_t t0 = clock_.now();
        app.runTask(t.id, k, t0);
        const std::int64_t dt = clock_.now() - t0;
        TaskStats& s = stats_.tasks[static_cast<std::size_t>(t.id)];
        ++s.runs;
        s.last_ns = dt;
        if (dt > s.max_ns) s.max_ns = dt;
        if (dt > t.budget_ns) {
          ++s.overruns;
          faults.task_overrun = true;
        }
      }
      const std::int64_t work = clock_.now() - start;
      faults.tick_work_ns = work;
      if (work > stats_.max_tick_ns) stats_.max_tick_ns = work;
      if (work > config_.period_ns) {
        faults.tick_overrun = true;
        ++stats_.tick_overruns;
      }
      ++stats_.ticks;
      app.onTimingFaults(faults);
      // The next deadline on the grid. Less than a period behind, the next
      // tick runs at once (late); further behind (a long stall), the
      // deadlines passed over are skipped, counted, rather than run back to
      // back: ticks never bunch up. The overrun or slip that caused it is
      // already a fault for the supervisor.
      deadline_ += config_.period_ns;
      const std::int64_t behind_ns = clock_.now() - deadline_;
      if (behind_ns > config_.period_ns) {
        const std::int64_t skip = behind_ns / config_.period_ns;
        deadline_ += skip * config_.period_ns;
        stats_.skipped += static_cast<std::uint32_t>(skip);
      }
    }
  }

  const ExecutiveStats& stats() const { return stats_; }
  const ExecutiveConfig& config() const { return config_; }

 private:
  hal::Clock& clock_;
  ExecutiveConfig config_;
  ExecutiveStats stats_;
  std::int64_t deadline_ = 0;
  bool started_ = false;
};

}  // namespace dentibot::firmware
