// `dentibot latency`: the cyclic executive's wake-up latency on this
// machine, measured as cyclictest measures it — the time from each absolute
// CLOCK_MONOTONIC deadline (clock_nanosleep, TIMER_ABSTIME) to the moment
// the thread runs — with the executive's own code on an empty task table
// (the tasks do nothing, so only the wake-up is timed).
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>

namespace dentibot::firmware::robot {

struct LatencyHistogram {
  static constexpr int kBins = 10000;  // 1 us each; beyond: overflow
  std::array<std::uint32_t, kBins> bins{};
  std::uint32_t overflow = 0;
  std::uint64_t samples = 0;
  std::int64_t min_ns = INT64_MAX, max_ns = 0;
  double sum_ns = 0;
  std::uint32_t overruns = 0;  // woke more than one period late (the executive's slips)

  void add(std::int64_t latency_ns);
  double meanUs() const { return samples > 0 ? sum_ns / static_cast<double>(samples) * 1e-3 : 0.0; }
  // The smallest latency (us, bin resolution) at or above which (1 - q) of the samples lie.
  double quantileUs(double q) const;
};

struct LatencyRun {
  double seconds = 10.0;
  double hz = 100.0;
  int priority = 80;   // SCHED_FIFO; 0: normal
  int cpu = -1;
  bool lock_memory = true;
};

// Runs the measurement on the calling thread; progress to progress each
// second (nullptr: none). False when the executive could not run.
bool measureLatency(const LatencyRun& run, LatencyHistogram& histogram, std::FILE* progress);
void printLatency(const LatencyRun& run, const LatencyHistogram& h, std::FILE* out);

}  // namespace dentibot::firmware::robot
