// bench_ptm_analysis: the PTM error-sensitivity sweep (11 noise levels x
// 10,000 solves from 20 mm away = 110,000 solves per PTM type) on one core,
// and the per-solve cost. Numbers, not assertions.
#include <benchmark/benchmark.h>

#include "ptm_analysis.h"

using namespace dentibot::ptm_analysis;

namespace {

void BM_SensitivitySweepPerType(benchmark::State& st) {
  const auto types = ptmTypes();
  const auto& type = types[static_cast<std::size_t>(st.range(0))];
  const SensitivityConfig cfg = defaultSensitivityConfig();
  long solves = 0;
  for (auto _ : st) {
    for (double e : cfg.e_m) {
      benchmark::DoNotOptimize(sensitivityAt(type, dentibot::control::ptmNominalPose(), e, cfg.samples,
                                             cfg.guess_offset, cfg.seed));
      solves += cfg.samples;
    }
  }
  st.SetLabel(type.name);
  st.counters["solves"] = static_cast<double>(cfg.e_m.size()) * cfg.samples;
  st.counters["solves_per_s"] = benchmark::Counter(static_cast<double>(solves), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SensitivitySweepPerType)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
