#include "dentibot/firmware/robot/latency.h"

#include <algorithm>
#include <cmath>

#include "dentibot/firmware/executive.h"
#include "dentibot/firmware/monotonic_clock.h"

namespace dentibot::firmware::robot {

void LatencyHistogram::add(std::int64_t ns) {
  if (ns < 0) ns = 0;
  ++samples;
  sum_ns += static_cast<double>(ns);
  if (ns < min_ns) min_ns = ns;
  if (ns > max_ns) max_ns = ns;
  const std::int64_t us = ns / 1000;
  if (us >= kBins) {
    ++overflow;
  } else {
    ++bins[static_cast<std::size_t>(us)];
  }
}

double LatencyHistogram::quantileUs(double q) const {
  if (samples == 0) return 0.0;
  const auto need = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(samples)));
  std::uint64_t seen = 0;
  for (int i = 0; i < kBins; ++i) {
    seen += bins[static_cast<std::size_t>(i)];
    if (seen >= need) return static_cast<double>(i);
  }
  return static_cast<double>(max_ns) * 1e-3;
}

namespace {

// Every task does nothing; the executive times its own wake-ups.
struct EmptyApp {
  LatencyHistogram& h;
  std::uint64_t until_ticks;
  std::uint64_t ticks = 0;
  std::FILE* progress;
  std::uint64_t per_second;
  void runTask(TaskId, std::uint64_t, std::int64_t) {}
  void onTimingFaults(const TimingFaults& f) {
    h.add(f.wake_latency_ns);
    if (f.slip) ++h.overruns;
    ++ticks;
    if (progress != nullptr && per_second > 0 && ticks % per_second == 0) {
      std::fprintf(progress, "  %3llu s  max so far %.1f us\n", static_cast<unsigned long long>(ticks / per_second),
                   static_cast<double>(h.max_ns) * 1e-3);
      std::fflush(progress);
    }
  }
  bool keepRunning() const { return ticks < until_ticks; }
};

}  // namespace

bool measureLatency(const LatencyRun& run, LatencyHistogram& h, std::FILE* progress) {
  MonotonicClock clock;
  ExecutiveConfig ec;
  ec.period_ns = static_cast<std::int64_t>(std::llround(1e9 / run.hz));
  ec.outer_divider = 1;
  CyclicExecutive exec(clock, ec);
  const auto ticks = static_cast<std::uint64_t>(std::llround(run.seconds * run.hz));
  EmptyApp app{h, ticks, 0, progress, static_cast<std::uint64_t>(std::llround(run.hz))};
  exec.run(app, ticks);
  return h.samples == ticks;
}

void printLatency(const LatencyRun& run, const LatencyHistogram& h, std::FILE* out) {
  std::fprintf(out, "wake-up latency, %.0f Hz, %.1f s, %llu samples (SCHED_FIFO %d):\n", run.hz, run.seconds,
               static_cast<unsigned long long>(h.samples), run.priority);
  std::fprintf(out, "  min %.1f us  mean %.1f us  p99 %.0f us  p99.9 %.0f us  max %.1f us  overruns %u\n",
               h.samples > 0 ? static_cast<double>(h.min_ns) * 1e-3 : 0.0, h.meanUs(), h.quantileUs(0.99),
               h.quantileUs(0.999), static_cast<double>(h.max_ns) * 1e-3, h.overruns);
  std::fprintf(out, "  histogram (us: count)\n");
  int lo = 0;
  for (int hi = 1; lo < LatencyHistogram::kBins; hi *= 2) {
    std::uint64_t n = 0;
    for (int i = lo; i < hi && i < LatencyHistogram::kBins; ++i) n += h.bins[static_cast<std::size_t>(i)];
    if (n > 0) std::fprintf(out, "  %6d-%-6d %10llu\n", lo, std::min(hi, LatencyHistogram::kBins) - 1, static_cast<unsigned long long>(n));
    lo = hi;
  }
  if (h.overflow > 0) std::fprintf(out, "  >=%-11d %10u\n", LatencyHistogram::kBins, h.overflow);
}

}  // namespace dentibot::firmware::robot
