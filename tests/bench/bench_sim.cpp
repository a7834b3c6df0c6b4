// bench_sim: simulated seconds per wall-clock second of the alignment
// scenario (controller under the executive + plant at 1 kHz), one core, and
// the heap allocations made during each 60 s run (the loop must make none:
// tools/common/heap_counter.cpp counts every operator new).
#include <benchmark/benchmark.h>

#include "heap_counter.h"
#include "dentibot/firmware/sim_run.h"


namespace {

void BM_AlignmentScenario60s(benchmark::State& st) {
  dentibot::firmware::SimRunConfig cfg;
  cfg.duration = 60.0;
  cfg.inner_rate_hz = static_cast<double>(st.range(0));
  double sim_s = 0;
  long allocations = 0;
  for (auto _ : st) {
    const long before = dentibot::tools::heapAllocations();
    const auto r = dentibot::firmware::runSimulation(cfg);
    allocations += dentibot::tools::heapAllocations() - before;
    benchmark::DoNotOptimize(r.rms_translation_error);
    sim_s += 60.0;
  }
  st.counters["sim_s_per_wall_s"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
  st.counters["heap_allocations_per_60s"] =
      benchmark::Counter(static_cast<double>(allocations), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_AlignmentScenario60s)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
