// bench_sim: simulated seconds per wall-clock second of the alignment
// scenario (controller under the executive + plant at 1 kHz), one core.
#include <benchmark/benchmark.h>

#include "dentibot/firmware/sim_run.h"

namespace {

void BM_AlignmentScenario60s(benchmark::State& st) {
  dentibot::firmware::SimRunConfig cfg;
  cfg.duration = 60.0;
  cfg.inner_rate_hz = static_cast<double>(st.range(0));
  double sim_s = 0;
  for (auto _ : st) {
    const auto r = dentibot::firmware::runSimulation(cfg);
    benchmark::DoNotOptimize(r.rms_translation_error);
    sim_s += 60.0;
  }
  st.counters["sim_s_per_wall_s"] = benchmark::Counter(sim_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_AlignmentScenario60s)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
