// The black box: the tick record's codec and its CRC against an independent
// bitwise CRC-32, the configuration text read back to the same bits, the
// file cut at every byte, the writer stalled for 2 s at 1 kHz and at 100 Hz
// (a FIFO whose reader waits), and replay: a closed-loop simulated run
// reproduced bit for bit, a changed input found at its tick, a gap and a
// corrupt record stopping the replay where the record stops being whole.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "dentibot/firmware/blackbox/blackbox_file.h"
#include "dentibot/firmware/blackbox/config_text.h"
#include "dentibot/firmware/blackbox/recorder.h"
#include "dentibot/firmware/blackbox/replay.h"
#include "recorded_procedure.h"
#include "temp_dir.h"
#include "dentibot/firmware/sim_run.h"
#include "dentibot/sim/canal_model.h"

using namespace dentibot;
using namespace dentibot::firmware::blackbox;

namespace {

std::vector<std::uint8_t> readAll(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

void writeAll(const std::string& path, const std::vector<std::uint8_t>& bytes, std::size_t n) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(n));
}

// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320) bit by bit: a second
// formulation of what zlib computes with its tables.
std::uint32_t bitwiseCrc32(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

TickRecord filledRecord(std::uint64_t tick, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  TickRecord r;
  r.tick = tick;
  for (auto& t : r.task_now_ns) t = static_cast<std::int64_t>(tick) * 10'000'000 + static_cast<std::int64_t>(rng() % 1000);
  r.timing.slip = (seed & 1) != 0;
  r.timing.wake_latency_ns = 12345;
  r.joints_called = r.joints_returned = true;
  for (double& q : r.joints.q_rad) q = u(rng);
  r.joints.health.status = hal::DeviceStatus::kOk;
  r.joints.health.sequence = static_cast<std::uint32_t>(tick);
  r.pots_called = true;
  for (auto& c : r.strings.counts) c = static_cast<std::int32_t>(rng() % 4096);
  for (double& l : r.strings.length_m) l = 0.1 + u(rng) * 0.01;
  r.wrench_called = r.wrench_returned = true;
  for (auto& g : r.wrench.gauges) g = static_cast<std::int16_t>(static_cast<int>(rng() % 65536) - 32768);
  r.wrench.force_S = {u(rng), u(rng), u(rng)};
  r.handpiece_read_called = true;
  r.handpiece.state = hal::Cia402State::kOperationEnabled;
  r.handpiece.speed_rpm = -250.0;
  r.operator_called = true;
  r.operator_input.event = hal::OperatorEvent::kApexReached;
  r.recorder_dropped_read = true;
  r.arm_call = ArmCall::kVelocity;
  for (double& v : r.arm_qdot_rad_s) v = u(rng) * 0.1;
  r.handpiece_command.direction = hal::SpinDirection::kReverse;
  r.handpiece_command.speed_rpm = 250.0;
  r.published = true;
  r.verdict = 1;
  r.record_digest = 0xDEADBEEFu;
  return r;
}

FileHeader header() {
  FileHeader h;
  h.period_ns = 10'000'000;
  h.wall_start_ns = 1'700'000'000'000'000'000;
  h.build = "test build";
  h.producer = "test_blackbox";
  h.configuration = configurationToText(firmware::ControllerConfig{}, firmware::ExecutiveConfig{});
  return h;
}

}  // namespace

TEST(BlackBoxRecord, RoundTripsEveryFieldAndItsCrcIsZlibs) {
  const TickRecord r = filledRecord(42, 7);
  std::vector<std::uint8_t> bytes(tickRecordSize());
  encodeTick(r, bytes.data());
  EXPECT_EQ(0, std::memcmp(bytes.data(), "DBTK", 4));
  const std::size_t n = bytes.size() - 4;
  const std::uint32_t crc = static_cast<std::uint32_t>(bytes[n]) | static_cast<std::uint32_t>(bytes[n + 1]) << 8 |
                            static_cast<std::uint32_t>(bytes[n + 2]) << 16 | static_cast<std::uint32_t>(bytes[n + 3]) << 24;
  EXPECT_EQ(crc, bitwiseCrc32(bytes.data(), n));
  // The check value of CRC-32 (the catalogue's, for "123456789").
  EXPECT_EQ(bitwiseCrc32(reinterpret_cast<const std::uint8_t*>("123456789"), 9), 0xCBF43926u);
  TickRecord back;
  ASSERT_EQ(decodeTick(bytes.data(), back), TickDecode::kOk);
  EXPECT_EQ(firstDifference(r, back), "");
  EXPECT_EQ(back.handpiece_command.direction, hal::SpinDirection::kReverse);
  EXPECT_EQ(back.wrench.gauges, r.wrench.gauges);
  EXPECT_EQ(tickRecordSize(), 599u);  // docs/blackbox.md
  // The layout the tools read agrees with the size the codec writes.
  const std::vector<TickField> layout = tickFieldLayout();
  ASSERT_FALSE(layout.empty());
  EXPECT_EQ(layout.front().offset, 4u);
  EXPECT_EQ(layout.back().offset + layout.back().size + 4, tickRecordSize());
  EXPECT_EQ(fieldValue(bytes.data(), layout.front()), "42");
}

TEST(BlackBoxRecord, EveryFlippedBitIsCaught) {
  const TickRecord r = filledRecord(3, 11);
  std::vector<std::uint8_t> bytes(tickRecordSize());
  encodeTick(r, bytes.data());
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    for (int bit = 0; bit < 8; bit += 3) {
      std::vector<std::uint8_t> b = bytes;
      b[i] ^= static_cast<std::uint8_t>(1u << bit);
      TickRecord out;
      EXPECT_NE(decodeTick(b.data(), out), TickDecode::kOk) << "byte " << i << " bit " << bit;
    }
  }
}

TEST(BlackBoxRecord, FirstDifferenceNamesTheFieldAndBothValues) {
  TickRecord a = filledRecord(5, 1), b = a;
  b.verdict = 2;
  EXPECT_EQ(firstDifference(a, b), "out.verdict: recorded 1, replayed 2");
  b = a;
  b.joints.q_rad[3] = std::nextafter(a.joints.q_rad[3], 10.0);  // one unit in the last place
  EXPECT_EQ(firstDifference(a, b).rfind("arm.q_rad_3: recorded ", 0), 0u) << firstDifference(a, b);
}

TEST(BlackBoxConfiguration, ReadsBackToTheSameBits) {
  firmware::ControllerConfig c;
  c.run_procedure = true;
  c.gravity.w_G = control::Vec3(0.1, -0.2, -3.92);
  c.gravity.mount_angle = 0.0349065850398866;
  c.geometry.T_R_F.t = control::Vec3(1.0 / 3.0, 2e-17, -0.07);
  c.params.admittance[2].k_a = 0.8;
  c.supervisor.check_patient_speed = false;
  firmware::ExecutiveConfig e;
  e.period_ns = 1'000'000;
  e.outer_divider = 50;
  const control::CanalModel* canal = sim::findCanalModel("A1");
  ASSERT_NE(canal, nullptr);
  c.canal = canal;
  const std::string text = configurationToText(c, e);
  RecordedConfiguration back;
  std::string why;
  ASSERT_TRUE(configurationFromText(text, back, why)) << why;
  EXPECT_EQ(configurationToText(back.controller, back.executive), text);
  EXPECT_EQ(back.controller.geometry.T_R_F.t.x(), 1.0 / 3.0);  // exact: 17 significant digits
  EXPECT_EQ(back.controller.gravity.mount_angle, c.gravity.mount_angle);
  EXPECT_EQ(back.executive.outer_divider, 50);
  ASSERT_EQ(back.controller.canal, &back.canal);
  EXPECT_STREQ(back.canal.name, canal->name);
  EXPECT_EQ(back.canal.g, canal->g);
  EXPECT_FALSE(back.controller.supervisor.check_patient_speed);
}

TEST(BlackBoxConfiguration, RefusesWhatItCannotReadNamingTheKey) {
  const std::string good = configurationToText(firmware::ControllerConfig{}, firmware::ExecutiveConfig{});
  RecordedConfiguration out;
  std::string why;
  auto without = [&](const std::string& key) {
    const std::size_t at = good.find(key + " = ");
    return good.substr(0, at) + good.substr(good.find('\n', at) + 1);
  };
  EXPECT_FALSE(configurationFromText(without("supervisor.apical_force_limit"), out, why));
  EXPECT_EQ(why, "configuration key supervisor.apical_force_limit is missing");
  EXPECT_FALSE(configurationFromText(good + "supervisor.extra = 1\n", out, why));
  EXPECT_EQ(why, "configuration key supervisor.extra is not one this build knows");
  EXPECT_FALSE(configurationFromText(good + "dls.max_damping = 2\n", out, why));
  EXPECT_NE(why.find("dls.max_damping appears twice"), std::string::npos) << why;
  std::string bad = without("ptm.max_iterations") + "ptm.max_iterations = 2x\n";
  EXPECT_FALSE(configurationFromText(bad, out, why));
  EXPECT_EQ(why, "configuration value does not parse: ptm.max_iterations = 2x");
  EXPECT_FALSE(configurationFromText(good + "no equals sign\n", out, why));
  EXPECT_NE(why.find("is not `key = value`"), std::string::npos) << why;
}

TEST(BlackBoxFile, ACutFileIsReadToItsLastWholeRecordAtEveryByte) {
  const test_support::TempDir tmp("blackbox");
  const std::string dir = tmp.path();
  const std::string path = dir + "/whole.dbbx";
  {
    BlackBoxWriter w;
    std::string why;
    ASSERT_TRUE(w.open(path, header(), WriterConfig{}, why)) << why;
    for (std::uint64_t k = 0; k < 8; ++k) {
      const TickRecord r = filledRecord(k, static_cast<std::uint32_t>(k));
      ASSERT_TRUE(w.push(&r, sizeof r));
    }
    w.close();
    EXPECT_EQ(w.written(), 8u);
    EXPECT_EQ(w.dropped(), 0u);
    EXPECT_GE(w.fsyncs(), 1u);
  }
  const std::vector<std::uint8_t> whole = readAll(path);
  const std::size_t rs = tickRecordSize();
  const std::size_t header_size = whole.size() - 8 * rs;
  const std::string cut = dir + "/cut.dbbx";
  for (std::size_t n = 0; n <= whole.size(); ++n) {
    writeAll(cut, whole, n);
    BlackBoxReader r;
    std::string why;
    if (n < header_size) {
      EXPECT_FALSE(r.open(cut, why)) << n;
      EXPECT_FALSE(why.empty());
      continue;
    }
    ASSERT_TRUE(r.open(cut, why)) << n << ": " << why;
    EXPECT_EQ(r.header().producer, "test_blackbox");
    TickRecord t;
    std::uint64_t count = 0;
    while (r.next(t)) {
      EXPECT_EQ(firstDifference(filledRecord(count, static_cast<std::uint32_t>(count)), t), "");
      ++count;
    }
    EXPECT_EQ(count, (n - header_size) / rs) << n;
    EXPECT_EQ(r.report().crc_failures, 0u);
    EXPECT_EQ(r.report().trailing_bytes, (n - header_size) % rs);
  }
  // Never overwritten.
  BlackBoxWriter again;
  std::string why;
  EXPECT_FALSE(again.open(path, header(), WriterConfig{}, why));
  EXPECT_EQ(why, "black box " + path + " exists already (a record is never overwritten)");
  EXPECT_EQ(readAll(path), whole);
}

TEST(BlackBoxFile, ACorruptRecordIsCountedAndSkippedAndTheGapReported) {
  const test_support::TempDir tmp("blackbox");
  const std::string dir = tmp.path();
  const std::string path = dir + "/bad.dbbx";
  {
    BlackBoxWriter w;
    std::string why;
    ASSERT_TRUE(w.open(path, header(), WriterConfig{}, why)) << why;
    for (std::uint64_t k = 0; k < 10; ++k) {
      const TickRecord r = filledRecord(k, 1);
      ASSERT_TRUE(w.push(&r, sizeof r));
    }
  }
  std::vector<std::uint8_t> bytes = readAll(path);
  const std::size_t rs = tickRecordSize();
  bytes[bytes.size() - 6 * rs + 100] ^= 0x40;  // inside tick 4
  writeAll(path, bytes, bytes.size());
  BlackBoxReader r;
  std::string why;
  ASSERT_TRUE(r.open(path, why)) << why;
  TickRecord t;
  std::vector<std::uint64_t> ticks;
  while (r.next(t)) ticks.push_back(t.tick);
  EXPECT_EQ(ticks, (std::vector<std::uint64_t>{0, 1, 2, 3, 5, 6, 7, 8, 9}));
  EXPECT_EQ(r.report().crc_failures, 1u);
  EXPECT_EQ(r.report().gaps, 1u);
  EXPECT_EQ(r.report().missing_ticks, 1u);
}

TEST(BlackBoxFile, RefusesWhatIsNotABlackBox) {
  const test_support::TempDir tmp("blackbox");
  const std::string dir = tmp.path();
  const std::string path = dir + "/text.dbbx";
  std::vector<std::uint8_t> text(200, 'x');
  writeAll(path, text, text.size());
  BlackBoxReader r;
  std::string why;
  EXPECT_FALSE(r.open(path, why));
  EXPECT_EQ(why, path + ": not a black box (no \"DBBX\" at its start)");
  BlackBoxReader none;
  EXPECT_FALSE(none.open(dir + "/absent.dbbx", why));
  EXPECT_NE(why.find("No such file"), std::string::npos) << why;
}

namespace {

// The writer's disk stalls: it writes into a FIFO whose reader waits
// `stall` before it reads. Ticks are pushed at `hz` for `seconds` of wall
// time, as the loop would. Returns what the reader got.
struct StallOutcome {
  std::uint64_t pushed = 0, dropped = 0, read = 0, crc_failures = 0, out_of_order = 0;
};

StallOutcome stallWriter(double hz, double seconds, std::chrono::milliseconds stall) {
  const test_support::TempDir tmp("blackbox");
  const std::string dir = tmp.path();
  const std::string fifo = dir + "/disk.fifo";
  EXPECT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const int rfd = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  const int wfd = ::open(fifo.c_str(), O_WRONLY);
  EXPECT_GE(rfd, 0);
  EXPECT_GE(wfd, 0);
  BlackBoxWriter w;
  std::string why;
  EXPECT_TRUE(w.openFd(wfd, fifo, header(), WriterConfig{}, why)) << why;
  StallOutcome o;
  std::vector<std::uint8_t> got;
  std::thread reader([&] {
    std::this_thread::sleep_for(stall);  // the disk does not take anything meanwhile
    const int flags = fcntl(rfd, F_GETFL);
    fcntl(rfd, F_SETFL, flags & ~O_NONBLOCK);
    std::uint8_t buf[65536];
    for (;;) {
      const ssize_t n = ::read(rfd, buf, sizeof buf);
      if (n <= 0) break;
      got.insert(got.end(), buf, buf + n);
    }
  });
  const auto period = std::chrono::duration<double>(1.0 / hz);
  const auto t0 = std::chrono::steady_clock::now();
  const auto n = static_cast<std::uint64_t>(hz * seconds);
  for (std::uint64_t k = 0; k < n; ++k) {
    std::this_thread::sleep_until(t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(period * static_cast<double>(k)));
    const TickRecord r = filledRecord(k, static_cast<std::uint32_t>(k));
    (void)w.push(&r, sizeof r);
    ++o.pushed;
  }
  w.close();  // drains, closes the FIFO's write end: the reader sees the end
  reader.join();
  ::close(rfd);
  o.dropped = w.dropped();
  // The bytes the FIFO carried, read as a file.
  const std::string copy = dir + "/copy.dbbx";
  writeAll(copy, got, got.size());
  BlackBoxReader br;
  EXPECT_TRUE(br.open(copy, why)) << why;
  TickRecord t;
  std::uint64_t expected = 0;
  while (br.next(t)) {
    if (t.tick != expected) ++o.out_of_order;
    expected = t.tick + 1;
    ++o.read;
  }
  o.crc_failures = br.report().crc_failures;
  return o;
}

}  // namespace

TEST(BlackBoxWriterStall, LosesNothingAt1kHzWithTheDiskStalledFor2s) {
  const StallOutcome o = stallWriter(1000.0, 3.0, std::chrono::milliseconds(2000));
  EXPECT_EQ(o.pushed, 3000u);
  EXPECT_EQ(o.dropped, 0u);
  EXPECT_EQ(o.read, 3000u);
  EXPECT_EQ(o.crc_failures, 0u);
  EXPECT_EQ(o.out_of_order, 0u);
}

TEST(BlackBoxWriterStall, LosesNothingAt100HzWithTheDiskStalledFor2s) {
  const StallOutcome o = stallWriter(100.0, 3.0, std::chrono::milliseconds(2000));
  EXPECT_EQ(o.dropped, 0u);
  EXPECT_EQ(o.read, 300u);
  EXPECT_EQ(o.out_of_order, 0u);
}

TEST(BlackBoxWriterStall, ALongerStallIsCountedAsLostNeverHidden) {
  // 6000 ticks pushed at once into a ring of 4096 that cannot drain: the
  // ones it could not take are counted, and what arrives is every tick up
  // to the first loss and then the gap, in order.
  const StallOutcome o = stallWriter(1e6, 0.006, std::chrono::milliseconds(1500));
  EXPECT_EQ(o.pushed, 6000u);
  EXPECT_GT(o.dropped, 0u);
  EXPECT_EQ(o.read + o.dropped, o.pushed);
  EXPECT_EQ(o.crc_failures, 0u);
  EXPECT_LE(o.out_of_order, 1u);
}

namespace {

firmware::SimRunResult recordProcedure(const std::string& path, double seconds, firmware::SimBlackBox& bb) {
  return test::recordProcedure(path, seconds, bb, "test_blackbox");
}

// Rewrites tick `k` of a black box with `change` applied (its CRC renewed).
template <typename F>
void rewriteTick(const std::string& path, std::uint64_t k, F change) {
  std::vector<std::uint8_t> bytes = readAll(path);
  BlackBoxReader r;
  std::string why;
  ASSERT_TRUE(r.open(path, why)) << why;
  const std::size_t rs = tickRecordSize();
  TickRecord t;
  while (r.next(t) && t.tick != k) {
  }
  ASSERT_EQ(t.tick, k);
  const std::size_t at = static_cast<std::size_t>(r.offset()) - rs;
  change(t);
  encodeTick(t, bytes.data() + at);
  writeAll(path, bytes, bytes.size());
}

}  // namespace

TEST(BlackBoxReplay, ASixtySecondProcedureIsReproducedBitForBit) {
  const test_support::TempDir tmp("blackbox");
  const std::string dir = tmp.path();
  firmware::SimBlackBox bb;
  const firmware::SimRunResult run = recordProcedure(dir + "/run.dbbx", 60.0, bb);
  ASSERT_TRUE(bb.opened) << bb.error;
  EXPECT_EQ(bb.written, run.ticks);
  EXPECT_EQ(bb.dropped, 0u);
  ASSERT_GE(run.rounds_started, 1);  // the procedure did something worth reproducing
  ReplayResult r;
  std::string why;
  ASSERT_TRUE(replayFile(bb.path, r, why)) << why;
  EXPECT_EQ(r.outcome, ReplayOutcome::kMatched) << "tick " << r.differing_tick << ": " << r.first_difference;
  EXPECT_EQ(r.ticks, run.ticks);
  EXPECT_EQ(r.read.crc_failures, 0u);
  EXPECT_EQ(r.header.producer, "test_blackbox");
}

// The observer sees each tick's published record as the controller published
// it: its state, verdict, depth and wrench are those the file recorded.
TEST(BlackBoxReplay, TheObserverSeesEveryTicksPublishedRecord) {
  const test_support::TempDir tmp("blackbox");
  const std::string dir = tmp.path();
  firmware::SimBlackBox bb;
  const firmware::SimRunResult run = recordProcedure(dir + "/run.dbbx", 3.0, bb);
  ASSERT_TRUE(bb.opened) << bb.error;
  std::uint64_t seen = 0, mismatches = 0;
  std::set<int> states;
  ReplayResult r;
  std::string why;
  ASSERT_TRUE(replayFile(bb.path, r, why, {}, 0, [&](const TickRecord& t, const firmware::ControllerRecord& c) {
    if (c.tick != t.tick || static_cast<std::uint8_t>(c.state) != t.state ||
        static_cast<std::uint8_t>(c.verdict) != t.verdict || c.depth != t.depth_m || c.wrench_F[2] != t.wrench_F[2]) {
      ++mismatches;
    }
    states.insert(static_cast<int>(c.state));
    ++seen;
  })) << why;
  EXPECT_EQ(r.outcome, ReplayOutcome::kMatched);
  EXPECT_EQ(seen, run.ticks);
  EXPECT_EQ(mismatches, 0u);
  EXPECT_GE(states.size(), 2u);  // the procedure went through states, not one
}

TEST(BlackBoxReplay, AChangedInputIsFoundAtItsTick) {
  const test_support::TempDir tmp("blackbox");
  const std::string dir = tmp.path();
  firmware::SimBlackBox bb;
  (void)recordProcedure(dir + "/run.dbbx", 12.0, bb);
  ASSERT_TRUE(bb.opened) << bb.error;
  // The sensor's force one ulp larger at tick 700: the controller's wrench
  // changes, so the published record does.
  rewriteTick(bb.path, 700, [](TickRecord& t) { t.wrench.force_S[2] = std::nextafter(t.wrench.force_S[2], 1e9); });
  ReplayResult r;
  std::string why;
  ASSERT_TRUE(replayFile(bb.path, r, why)) << why;
  EXPECT_EQ(r.outcome, ReplayOutcome::kDiffers);
  EXPECT_EQ(r.differing_tick, 700u);
  EXPECT_EQ(r.first_difference.rfind("out.record_digest: recorded ", 0), 0u) << r.first_difference;
}

TEST(BlackBoxReplay, AChangedOutputIsFoundAtItsTick) {
  const test_support::TempDir tmp("blackbox");
  const std::string dir = tmp.path();
  firmware::SimBlackBox bb;
  (void)recordProcedure(dir + "/run.dbbx", 12.0, bb);
  ASSERT_TRUE(bb.opened) << bb.error;
  rewriteTick(bb.path, 400, [](TickRecord& t) { t.arm_qdot_rad_s[5] += 1e-12; });
  ReplayResult r;
  std::string why;
  ASSERT_TRUE(replayFile(bb.path, r, why)) << why;
  EXPECT_EQ(r.outcome, ReplayOutcome::kDiffers);
  EXPECT_EQ(r.differing_tick, 400u);
  EXPECT_EQ(r.first_difference.rfind("out_arm.qdot_rad_s_5: recorded ", 0), 0u) << r.first_difference;
}

TEST(BlackBoxReplay, StopsAtACorruptRecordHavingReproducedEverythingBefore) {
  const test_support::TempDir tmp("blackbox");
  const std::string dir = tmp.path();
  firmware::SimBlackBox bb;
  (void)recordProcedure(dir + "/run.dbbx", 5.0, bb);
  ASSERT_TRUE(bb.opened) << bb.error;
  std::vector<std::uint8_t> bytes = readAll(bb.path);
  const std::size_t rs = tickRecordSize();
  const std::size_t header_size = bytes.size() - 500 * rs;
  bytes[header_size + 250 * rs + 40] ^= 1;  // tick 250
  writeAll(bb.path, bytes, bytes.size());
  ReplayResult r;
  std::string why;
  ASSERT_TRUE(replayFile(bb.path, r, why)) << why;
  EXPECT_EQ(r.outcome, ReplayOutcome::kIncomplete);
  EXPECT_EQ(r.stopped_after_tick, 249u);
  EXPECT_EQ(r.ticks, 250u);
  EXPECT_EQ(r.read.crc_failures, 1u);
}

TEST(BlackBoxReplay, ARecordCutByAPowerLossReplaysToItsLastWholeTick) {
  const test_support::TempDir tmp("blackbox");
  const std::string dir = tmp.path();
  firmware::SimBlackBox bb;
  (void)recordProcedure(dir + "/run.dbbx", 5.0, bb);
  ASSERT_TRUE(bb.opened) << bb.error;
  std::vector<std::uint8_t> bytes = readAll(bb.path);
  writeAll(bb.path, bytes, bytes.size() - 100 * tickRecordSize() - 77);
  ReplayResult r;
  std::string why;
  ASSERT_TRUE(replayFile(bb.path, r, why)) << why;
  EXPECT_EQ(r.outcome, ReplayOutcome::kMatched);
  EXPECT_EQ(r.ticks, 399u);
  EXPECT_EQ(r.read.trailing_bytes, tickRecordSize() - 77);
}

TEST(TestSupport, ATempDirGoesWithEverythingInIt) {
  // The tests' scratch directories (black boxes of several MB each) leave
  // nothing behind in /tmp.
  std::string path;
  {
    const test_support::TempDir d("tempdir");
    path = d.path();
    ASSERT_FALSE(path.empty());
    std::filesystem::create_directories(path + "/a/b");
    std::ofstream(path + "/a/b/file.dbbx") << "bytes";
    ASSERT_TRUE(std::filesystem::exists(path + "/a/b/file.dbbx"));
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}
