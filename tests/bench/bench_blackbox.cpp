// bench_blackbox: what the black box costs the control loop per tick — the
// digest of the published record, the copy of the tick record into the
// ring — and, outside the loop, what the writer thread spends encoding a
// record; beside them a whole tick of the controller (ControllerApp under
// the executive against the simulated plant, from bench_sim's 100 Hz run)
// for the ratio. And a recorded 60 s procedure against an unrecorded one.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>
#include <unistd.h>

#include "dentibot/firmware/blackbox/blackbox_file.h"
#include "dentibot/firmware/blackbox/tick_record.h"
#include "dentibot/firmware/sim_run.h"
#include "dentibot/sim/canal_model.h"

namespace {

using namespace dentibot::firmware;

void BM_DigestPublishedRecord(benchmark::State& st) {
  ControllerRecord r;
  r.p_meas.setConstant(0.001);
  r.wrench_F.setConstant(0.5);
  for (auto _ : st) {
    r.tick++;
    benchmark::DoNotOptimize(blackbox::digest(r));
  }
}
BENCHMARK(BM_DigestPublishedRecord);

void BM_PushTickIntoRing(benchmark::State& st) {
  static blackbox::BlackBoxWriter::Ring ring;
  blackbox::TickRecord r;
  blackbox::TickRecord out;
  for (auto _ : st) {
    r.tick++;
    benchmark::DoNotOptimize(ring.push(&r, sizeof r));
    ring.pop(out);  // (the writer's side, to keep the ring from filling)
  }
}
BENCHMARK(BM_PushTickIntoRing);

void BM_EncodeTickOnTheWriter(benchmark::State& st) {
  blackbox::TickRecord r;
  std::string buf(blackbox::tickRecordSize(), '\0');
  for (auto _ : st) {
    r.tick++;
    blackbox::encodeTick(r, reinterpret_cast<std::uint8_t*>(buf.data()));
    benchmark::DoNotOptimize(buf.data());
  }
}
BENCHMARK(BM_EncodeTickOnTheWriter);

void procedure60s(benchmark::State& st, bool record) {
  int n = 0;
  for (auto _ : st) {
    SimRunConfig cfg;
    cfg.procedure = true;
    cfg.canal = dentibot::sim::findCanalModel("A1");
    cfg.insertion_depth = -1e-3;
    cfg.duration = 60.0;
    SimBlackBox bb;
    char dir[] = "/tmp/bench-blackbox-XXXXXX";
    if (record) {
      if (mkdtemp(dir) == nullptr) st.SkipWithError("mkdtemp");
      bb.path = std::string(dir) + "/run" + std::to_string(n++) + ".dbbx";
      cfg.black_box = &bb;
    }
    const SimRunResult r = runSimulation(cfg);
    benchmark::DoNotOptimize(r.ticks);
    if (record) {
      std::remove(bb.path.c_str());
      rmdir(dir);
    }
  }
  st.counters["ticks_per_s"] = benchmark::Counter(6000.0 * static_cast<double>(st.iterations()), benchmark::Counter::kIsRate);
}
void BM_Procedure60sUnrecorded(benchmark::State& st) { procedure60s(st, false); }
void BM_Procedure60sRecorded(benchmark::State& st) { procedure60s(st, true); }
BENCHMARK(BM_Procedure60sUnrecorded)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Procedure60sRecorded)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
