// Telemetry: the record's wire layout against docs/telemetry.md (bytes at
// their documented offsets, written out by hand), the versioning rule, the
// publisher and the robot's sender thread over loopback UDP, and the
// receiver's sequence accounting.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <thread>
#include <vector>

#include "dentibot/firmware/telemetry_publisher.h"
#include "dentibot/firmware/telemetry_record.h"
#include "telemetry_feed.h"
#include "udp_receiver.h"

using namespace dentibot;
using namespace dentibot::firmware;
namespace wire = dentibot::firmware::telemetry;

namespace {

std::uint64_t le(const std::vector<std::uint8_t>& b, std::size_t at, int n) {
  std::uint64_t v = 0;
  for (int i = n - 1; i >= 0; --i) v = (v << 8) | b[at + static_cast<std::size_t>(i)];
  return v;
}

double leDouble(const std::vector<std::uint8_t>& b, std::size_t at) {
  const std::uint64_t bits = le(b, at, 8);
  double d = 0;
  std::memcpy(&d, &bits, 8);
  return d;
}

wire::Record sampleRecord() {
  wire::Record r;
  r.every = 5;
  r.sequence = 0x0102030405060708ULL;
  r.tick = 123456;
  r.t_ns = -42;
  for (std::size_t i = 0; i < 6; ++i) {
    r.q_rad[i] = 0.1 * static_cast<double>(i + 1);
    r.T_F_P[i] = -0.01 * static_cast<double>(i + 1);
    r.wrench_F[i] = 1.5 + static_cast<double>(i);
    r.error[i] = 1e-4 * static_cast<double>(i + 1);
  }
  r.depth_m = 0.0125;
  r.canal_length_m = 0.021;
  r.desired_force_N = 1.0;
  r.spin_command_rpm = -300.0;
  r.handpiece_speed_rpm = 299.5;
  r.handpiece_torque_Nm = 4.5e-3;
  r.force_limit_N = 3.9;
  r.torque_limit_Nm = 12e-3;
  r.arm_age_ns = 3'000'000;
  r.pots_age_ns = -1;
  r.wrench_age_ns = 7;
  r.wake_latency_ns = 120'000;
  r.tick_work_ns = 430'000;
  r.state = 2;
  r.transition = 9;
  r.verdict = 1;
  r.reason = 4;
  r.ptm_status = 1;
  r.ptm_iterations = 3;
  r.flags = wire::kPoseValid | wire::kHandpieceRead;
  r.dropped = 0xA0B0C0D0u;
  return r;
}

std::vector<std::uint8_t> encoded(const wire::Record& r) {
  std::vector<std::uint8_t> b(wire::kRecordSize + 16, 0xEE);
  EXPECT_EQ(wire::encode(r, b.data(), b.size()), wire::kRecordSize);
  b.resize(wire::kRecordSize);
  return b;
}

TEST(TelemetryRecord, FieldsSitAtTheirDocumentedOffsetsLittleEndian) {
  const auto b = encoded(sampleRecord());
  ASSERT_EQ(b.size(), 352u);
  EXPECT_EQ(std::string(b.begin(), b.begin() + 4), "DBTM");
  EXPECT_EQ(le(b, 4, 2), 1u);    // major
  EXPECT_EQ(le(b, 6, 2), 0u);    // minor
  EXPECT_EQ(le(b, 8, 2), 352u);  // size
  EXPECT_EQ(le(b, 10, 2), 5u);   // every
  EXPECT_EQ(le(b, 12, 4), 0u);   // reserved
  // sequence, least significant byte first
  EXPECT_EQ((std::vector<std::uint8_t>(b.begin() + 16, b.begin() + 24)),
            (std::vector<std::uint8_t>{0x08, 0x07, 0x06, 0x05, 0x04, 0x03, 0x02, 0x01}));
  EXPECT_EQ(le(b, 24, 8), 123456u);
  EXPECT_EQ(le(b, 32, 8), 0xFFFFFFFFFFFFFFD6ULL);  // -42, two's complement
  // 0.1 as IEEE-754 binary64 is 0x3FB999999999999A.
  EXPECT_EQ(le(b, 40, 8), 0x3FB999999999999AULL);
  EXPECT_EQ(leDouble(b, 80), 0.1 * 6);           // q6
  EXPECT_EQ(leDouble(b, 88), -0.01);             // T_F_P x
  EXPECT_EQ(leDouble(b, 136), 1.5);              // f_x
  EXPECT_EQ(leDouble(b, 176), 6.5);              // tau_z
  EXPECT_EQ(leDouble(b, 184), 1e-4);             // error x
  EXPECT_EQ(leDouble(b, 232), 0.0125);           // depth
  EXPECT_EQ(leDouble(b, 240), 0.021);            // canal length
  EXPECT_EQ(leDouble(b, 248), 1.0);              // desired force
  EXPECT_EQ(leDouble(b, 256), -300.0);           // spin command
  EXPECT_EQ(leDouble(b, 264), 299.5);            // drive speed
  EXPECT_EQ(leDouble(b, 272), 4.5e-3);           // drive torque
  EXPECT_EQ(leDouble(b, 280), 3.9);              // S2 force
  EXPECT_EQ(leDouble(b, 288), 12e-3);            // S2 torque
  EXPECT_EQ(le(b, 296, 8), 3'000'000u);          // arm age
  EXPECT_EQ(le(b, 304, 8), 0xFFFFFFFFFFFFFFFFULL);  // pots age -1: never
  EXPECT_EQ(le(b, 312, 8), 7u);
  EXPECT_EQ(le(b, 320, 8), 120'000u);
  EXPECT_EQ(le(b, 328, 8), 430'000u);
  EXPECT_EQ((std::vector<std::uint8_t>(b.begin() + 336, b.begin() + 344)),
            (std::vector<std::uint8_t>{2, 9, 1, 4, 1, 3, 0x09, 0}));
  EXPECT_EQ(le(b, 344, 4), 0xA0B0C0D0u);
  EXPECT_EQ(le(b, 348, 4), 0u);
}

TEST(TelemetryRecord, DecodesWhatItEncodes) {
  const wire::Record in = sampleRecord();
  const auto b = encoded(in);
  wire::Record out;
  ASSERT_EQ(wire::decode(b.data(), b.size(), out), wire::DecodeStatus::kOk);
  EXPECT_EQ(out.every, in.every);
  EXPECT_EQ(out.sequence, in.sequence);
  EXPECT_EQ(out.tick, in.tick);
  EXPECT_EQ(out.t_ns, in.t_ns);
  EXPECT_EQ(out.q_rad, in.q_rad);
  EXPECT_EQ(out.T_F_P, in.T_F_P);
  EXPECT_EQ(out.wrench_F, in.wrench_F);
  EXPECT_EQ(out.error, in.error);
  EXPECT_EQ(out.depth_m, in.depth_m);
  EXPECT_EQ(out.torque_limit_Nm, in.torque_limit_Nm);
  EXPECT_EQ(out.pots_age_ns, -1);
  EXPECT_EQ(out.tick_work_ns, in.tick_work_ns);
  EXPECT_EQ(out.reason, in.reason);
  EXPECT_EQ(out.flags, in.flags);
  EXPECT_EQ(out.dropped, in.dropped);
}

TEST(TelemetryRecord, VersioningRule) {
  auto b = encoded(sampleRecord());
  wire::Record out;
  // A later minor of the same major: fields appended; the known ones are read.
  std::vector<std::uint8_t> later = b;
  later[6] = 3;                                       // 1.3
  later.insert(later.end(), {1, 2, 3, 4, 5, 6, 7, 8});  // an appended field
  later[8] = static_cast<std::uint8_t>(later.size() & 0xFF);
  later[9] = static_cast<std::uint8_t>(later.size() >> 8);
  ASSERT_EQ(wire::decode(later.data(), later.size(), out), wire::DecodeStatus::kOk);
  EXPECT_EQ(out.version_minor, 3);
  EXPECT_EQ(out.dropped, 0xA0B0C0D0u);
  // Another major: refused.
  std::vector<std::uint8_t> v2 = b;
  v2[4] = 2;
  EXPECT_EQ(wire::decode(v2.data(), v2.size(), out), wire::DecodeStatus::kOtherMajor);
  // Not ours, cut, or a size field that lies.
  std::vector<std::uint8_t> other = b;
  other[0] = 'X';
  EXPECT_EQ(wire::decode(other.data(), other.size(), out), wire::DecodeStatus::kBadMagic);
  EXPECT_EQ(wire::decode(b.data(), 15, out), wire::DecodeStatus::kTooShort);
  EXPECT_EQ(wire::decode(b.data(), 200, out), wire::DecodeStatus::kSizeMismatch);
  std::vector<std::uint8_t> short_declared(b.begin(), b.begin() + 200);
  short_declared[8] = 200;
  short_declared[9] = 0;
  EXPECT_EQ(wire::decode(short_declared.data(), short_declared.size(), out), wire::DecodeStatus::kTooShort);
  EXPECT_EQ(wire::encode(sampleRecord(), b.data(), 351), 0u);  // too small a buffer: nothing written
}

TEST(TelemetryRecord, TakesTheControllersRecordAndTheRunsConstants) {
  ControllerRecord c;
  c.tick = 77;
  c.t_ns = 770'000'000;
  c.q_rad = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  c.p_meas << 0.001, 0.002, 0.03, 0.01, 0.02, 0.03;
  c.wrench_F << 0.1, 0.2, -1.2, 1e-3, 2e-3, 5e-3;
  c.error << 1e-4, 0, 0, 0, 0, 1e-3;
  c.state = fsm::ProcedureState::kCleaningShaping;
  c.verdict = Verdict::kHrc;
  c.reason = FreezeReason::kStaleArm;
  c.depth = 0.009;
  c.desired_force = 1.0;
  c.spin_rpm = 300;
  c.apex_warning = true;
  c.pose_valid = true;
  c.arm_age_ns = 5;
  c.prev_tick_work_ns = 9;
  const wire::Record r = wire::fromController(c, wire::RunConstants{0.021, 3.9, 0.012});
  EXPECT_EQ(r.tick, 77u);
  EXPECT_EQ(r.q_rad[5], 0.6);
  EXPECT_EQ(r.T_F_P[2], 0.03);
  EXPECT_EQ(r.wrench_F[2], -1.2);
  EXPECT_EQ(r.error[5], 1e-3);
  EXPECT_EQ(r.state, static_cast<std::uint8_t>(fsm::ProcedureState::kCleaningShaping));
  EXPECT_EQ(r.verdict, static_cast<std::uint8_t>(Verdict::kHrc));
  EXPECT_EQ(r.reason, static_cast<std::uint8_t>(FreezeReason::kStaleArm));
  EXPECT_EQ(r.canal_length_m, 0.021);
  EXPECT_EQ(r.force_limit_N, 3.9);
  EXPECT_EQ(r.flags, wire::kPoseValid | wire::kApexWarning);
  EXPECT_EQ(r.arm_age_ns, 5);
  EXPECT_EQ(r.tick_work_ns, 9);
}

// The receiving end on loopback, with the publisher's destination for it.
struct Receiver : test_support::LoopbackUdpReceiver {
  std::vector<wire::Record> records(int timeout_ms = 300) const {
    std::vector<wire::Record> out;
    for (const auto& d : drain(timeout_ms)) {
      wire::Record r;
      if (wire::decode(d.data(), d.size(), r) == wire::DecodeStatus::kOk) out.push_back(r);
    }
    return out;
  }
  TelemetryDestination destination(std::uint16_t every) const {
    TelemetryDestination d;
    char why[100];
    EXPECT_TRUE(drivers::parseUdpEndpoint(address().c_str(), d.endpoint, why, sizeof why));
    d.every = every;
    return d;
  }
};

TEST(TelemetryPublisher, SendsEveryTickAndEveryNthToTheirDestinations) {
  Receiver full, decimated;
  TelemetryPublisher pub(wire::RunConstants{0.02, 3.9, 0.012});
  std::string why;
  ASSERT_TRUE(pub.open({full.destination(1), decimated.destination(5)}, why)) << why;
  for (std::uint64_t k = 0; k < 20; ++k) {
    ControllerRecord c;
    c.tick = k;
    c.depth = 1e-3 * static_cast<double>(k);
    pub.publish(c, 3);
  }
  const auto a = full.records();
  const auto b = decimated.records();
  ASSERT_EQ(a.size(), 20u);
  ASSERT_EQ(b.size(), 4u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].sequence, i);
    EXPECT_EQ(a[i].tick, i);
    EXPECT_EQ(a[i].every, 1);
    EXPECT_EQ(a[i].dropped, 3u);
    EXPECT_EQ(a[i].canal_length_m, 0.02);
  }
  for (std::size_t i = 0; i < b.size(); ++i) {
    EXPECT_EQ(b[i].sequence, i);
    EXPECT_EQ(b[i].tick, 5 * i);
    EXPECT_EQ(b[i].every, 5);
  }
  EXPECT_EQ(pub.counters(0).sent, 20u);
  EXPECT_EQ(pub.counters(1).sent, 4u);
}

TEST(TelemetryPublisher, NoListenerNeverBlocksAndIsCounted) {
  std::uint16_t port = 0;
  {
    Receiver gone;  // a port that was just free: nobody listens on it now
    port = gone.port();
  }
  TelemetryDestination d;
  char why[100];
  ASSERT_TRUE(drivers::parseUdpEndpoint(("127.0.0.1:" + std::to_string(port)).c_str(), d.endpoint, why, sizeof why));
  TelemetryPublisher pub;
  std::string err;
  ASSERT_TRUE(pub.open({d}, err)) << err;
  for (std::uint64_t k = 0; k < 1000; ++k) {
    ControllerRecord c;
    c.tick = k;
    pub.publish(c, 0);
  }
  const TelemetryStreamCounters tc = pub.counters(0);
  EXPECT_EQ(tc.sent + tc.dropped + tc.failed, 1000u);
  EXPECT_GT(tc.dropped, 0u);  // the port-unreachable answers come back as refusals
  EXPECT_EQ(tc.failed, 0u);
}

TEST(TelemetryPublisher, BadDestinationsAreNamed) {
  drivers::UdpEndpoint e;
  char why[160];
  EXPECT_FALSE(drivers::parseUdpEndpoint("robot.local:7600", e, why, sizeof why));
  EXPECT_NE(std::string(why).find("numeric IPv4"), std::string::npos) << why;
  EXPECT_FALSE(drivers::parseUdpEndpoint("127.0.0.1:0", e, why, sizeof why));
  EXPECT_NE(std::string(why).find("port"), std::string::npos) << why;
  EXPECT_FALSE(drivers::parseUdpEndpoint("127.0.0.1", e, why, sizeof why));
  EXPECT_FALSE(drivers::parseUdpEndpoint("127.0.0.1:76x", e, why, sizeof why));
  ASSERT_TRUE(drivers::parseUdpEndpoint("localhost:7600", e, why, sizeof why));
  EXPECT_EQ(e.port, 7600);
}

TEST(TelemetrySender, DrainsTheRingFromItsOwnThreadAndEverythingOnStop) {
  Receiver rx;
  TelemetryPublisher pub;
  std::string why;
  ASSERT_TRUE(pub.open({rx.destination(1)}, why)) << why;
  static TelemetrySender::Ring ring;
  TelemetrySender sender(ring, pub);
  sender.start(-1);
  std::uint64_t pushed = 0;
  for (std::uint64_t k = 0; k < 2000; ++k) {
    ControllerRecord c;
    c.tick = k;
    // The loop's side: never waits; a full ring drops and counts.
    if (ring.push(&c, sizeof c)) ++pushed;
    if (k % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  sender.stop();
  EXPECT_EQ(sender.drained(), pushed);
  EXPECT_EQ(pushed + ring.dropped(), 2000u);
  const auto got = rx.records();
  EXPECT_EQ(got.size(), pushed);
  for (std::size_t i = 1; i < got.size(); ++i) EXPECT_GT(got[i].tick, got[i - 1].tick);
}

// ---------------------------------------------------------------- receiver

std::vector<std::uint8_t> datagram(std::uint64_t sequence, std::uint16_t every = 1) {
  wire::Record r;
  r.sequence = sequence;
  r.tick = sequence * every;
  r.every = every;
  return encoded(r);
}

TEST(TelemetryFeed, CountsLostReorderedAndDuplicatedRecords) {
  tools::telemetry_feed::FeedMonitor m;
  for (std::uint64_t s : {0, 1, 2, 4, 3, 3, 5, 9, 7}) {
    const auto d = datagram(s);
    ASSERT_EQ(m.feed(d.data(), d.size(), 0.0), wire::DecodeStatus::kOk);
  }
  const auto* st = m.stream(1);
  ASSERT_NE(st, nullptr);
  EXPECT_EQ(st->received, 8u);    // 0 1 2 4 3 5 9 7
  EXPECT_EQ(st->duplicated, 1u);  // the second 3
  EXPECT_EQ(st->reordered, 2u);   // 3 after 4, 7 after 9
  EXPECT_EQ(st->lost, 2u);        // 6 and 8 never came (7 did, late)
  EXPECT_EQ(m.latest().sequence, 9u);  // the view shows the newest, not the late one
}

TEST(TelemetryFeed, StreamsAreFollowedApartAndARestartedSenderIsNoticed) {
  tools::telemetry_feed::FeedMonitor m;
  for (std::uint64_t s = 0; s < 2000; ++s) {
    const auto d = datagram(s);
    m.feed(d.data(), d.size(), 0.0);
    if (s % 10 == 0) {
      const auto e = datagram(s / 10, 10);
      m.feed(e.data(), e.size(), 0.0);
    }
  }
  for (std::uint64_t s = 0; s < 5; ++s) {  // the controller started again
    const auto d = datagram(s);
    m.feed(d.data(), d.size(), 0.0);
  }
  ASSERT_EQ(m.streamCount(), 2u);
  EXPECT_EQ(m.stream(1)->restarts, 1u);
  EXPECT_EQ(m.stream(1)->lost, 0u);
  EXPECT_EQ(m.stream(10)->received, 200u);
  EXPECT_EQ(m.stream(10)->lost, 0u);
  const std::vector<std::uint8_t> junk = {'h', 'e', 'l', 'l', 'o'};
  EXPECT_EQ(m.feed(junk.data(), junk.size(), 0.0), wire::DecodeStatus::kTooShort);
  EXPECT_EQ(m.rejectedTotal(), 1u);
  EXPECT_NE(m.summary().find("stream 1/1: 2005 received, 0 lost"), std::string::npos) << m.summary();
}

TEST(TelemetryFeed, TheViewShowsWhatTheDentistAndTheEngineerWatch) {
  tools::telemetry_feed::FeedMonitor m;
  wire::Record r = sampleRecord();
  r.sequence = 0;
  r.every = 1;
  r.state = static_cast<std::uint8_t>(fsm::ProcedureState::kCleaningShaping);
  r.verdict = static_cast<std::uint8_t>(fsm::SafetyVerdict::kOk);
  r.reason = 0;
  r.wrench_F[2] = -2.5;   // the tissue pushes the file back: 2.5 N apical
  r.wrench_F[5] = 4e-3;   // 4 mN*m
  const auto d = encoded(r);
  m.feed(d.data(), d.size(), 10.0);
  const std::string v = m.view(10.5);
  for (const char* s : {"0.50 s ago", fsm::toString(fsm::ProcedureState::kCleaningShaping), "12.50 mm of 21.00 mm",
                        "apical  2.50 N of 3.90 N (S2)", "axial torque  4.00 of 12.00 mN*m", "arm 3.0 ms", "pots never",
                        "drive 300 rpm"}) {
    EXPECT_NE(v.find(s), std::string::npos) << s << "\n" << v;
  }
  const std::string row = tools::telemetry_feed::FeedMonitor::csvRow(m.latest());
  const std::string header = tools::telemetry_feed::FeedMonitor::csvHeader();
  auto fields = [](const std::string& s) { return std::count(s.begin(), s.end(), ',') + 1; };
  EXPECT_EQ(fields(row), fields(header));
}

}  // namespace
