// The bench monitor's decoding and bus health against frames written by hand
// from the protocol tables (INTERFACES.md 2, CiA 301/402) and values worked
// out by hand.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "bus_monitor.h"
#include "can_frames.h"
#include "can_frame_bits.h"

using namespace dentibot;
using namespace dentibot::canmon;
using hal::CanFrame;

namespace {

constexpr auto frame = test_support::canFrame;

constexpr std::int64_t kMs = 1'000'000;

// Big-endian float32 bytes.
void putF32(std::uint8_t* p, float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  p[0] = static_cast<std::uint8_t>(u >> 24);
  p[1] = static_cast<std::uint8_t>(u >> 16);
  p[2] = static_cast<std::uint8_t>(u >> 8);
  p[3] = static_cast<std::uint8_t>(u);
}

// The driver's start-up exchange with a board whose matrix is 2 on the
// diagonal, CpF 1000, CpT 100000, units N and N*m.
void bringUp(BusMonitor& m, std::int64_t& t) {
  m.feed(frame(0x207, {}), t += kMs);
  m.feed(frame(0x207, {0x00, 0x00, 0x03, 0xE8, 0x00, 0x01, 0x86, 0xA0}), t += 100'000);
  m.feed(frame(0x208, {}), t += kMs);
  m.feed(frame(0x208, {0x02, 0x03}), t += 100'000);
  for (int row = 0; row < 6; ++row) {
    m.feed(frame(0x202, {static_cast<std::uint8_t>(row)}), t += kMs);
    for (int part = 0; part < 3; ++part) {
      CanFrame f;
      f.id = 0x202 + static_cast<std::uint32_t>(part);
      f.len = 8;
      putF32(&f.data[0], 2 * part == row ? 2.0f : 0.0f);
      putF32(&f.data[4], 2 * part + 1 == row ? 2.0f : 0.0f);
      m.feed(f, t += 100'000);
    }
  }
}

// One gauge read: request, then the two response frames (sg in SG0..SG5 order).
FrameReport sample(BusMonitor& m, std::int64_t& t, const std::int16_t (&sg)[6], std::uint16_t status = 0) {
  auto hi = [](int v) { return static_cast<std::uint8_t>((static_cast<std::uint16_t>(v) >> 8) & 0xFF); };
  auto lo = [](int v) { return static_cast<std::uint8_t>(static_cast<std::uint16_t>(v) & 0xFF); };
  m.feed(frame(0x200, {}), t);
  m.feed(frame(0x200, {hi(status), lo(status), hi(sg[0]), lo(sg[0]), hi(sg[2]), lo(sg[2]), hi(sg[4]), lo(sg[4])}),
         t + 200'000);
  return m.feed(frame(0x201, {hi(sg[1]), lo(sg[1]), hi(sg[3]), lo(sg[3]), hi(sg[5]), lo(sg[5])}), t + 300'000);
}

bool hasAlarm(const FrameReport& r, const char* text) {
  for (const std::string& a : r.alarms)
    if (a.find(text) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(CanFrameBits, HandCountedFrames) {
  // ID 0, DLC 0: SOF..DLC (19 bits) and the CRC (0 for all-zero input, 15 bits)
  // are 34 dominant bits: a stuff bit after every fifth, 6 in all; plus 13.
  EXPECT_EQ(canCrc15(nullptr, 0), 0);
  EXPECT_EQ(frameBits(frame(0x000, {})), 34 + 6 + 13);
  // One ATI sample is 1 request + 2 responses, 253 bits before stuffing (INTERFACES.md 2).
  EXPECT_EQ(unstuffedFrameBits(frame(0x200, {})) + unstuffedFrameBits(frame(0x200, {0, 0, 0, 0, 0, 0, 0, 0})) +
                unstuffedFrameBits(frame(0x201, {0, 0, 0, 0, 0, 0})),
            253);
  EXPECT_EQ(unstuffedFrameBits(frame(0x1234 | CanFrame::kEffFlag, {1, 2})), 67 + 16);
  CanFrame rtr = frame(0x123 | CanFrame::kRtrFlag, {});
  rtr.len = 8;
  EXPECT_EQ(unstuffedFrameBits(rtr), 47);
  EXPECT_EQ(frameBits(frame(CanFrame::kErrFlag | 0x40, {0, 0, 0, 0, 0, 0, 0, 0})), 0);
}

TEST(CanFrameBits, StuffingStaysWithinTheWorstCase) {
  // ISO 11898: at most one stuff bit per 4 bits after the first 5 of the
  // 34 + 8n stuffed bits (standard id).
  for (std::uint32_t id = 0; id <= 0x7FF; id += 37) {
    for (std::uint8_t n = 0; n <= 8; ++n) {
      for (int pattern : {0x00, 0xFF, 0x55, 0x0F, 0xF0, 0x1E}) {
        CanFrame f;
        f.id = id;
        f.len = n;
        std::memset(f.data, pattern, 8);
        const int bits = frameBits(f);
        EXPECT_GE(bits, unstuffedFrameBits(f));
        EXPECT_LE(bits, unstuffedFrameBits(f) + (34 + 8 * n - 1) / 4);
      }
    }
  }
}

TEST(BusMonitor, ReadsTheCalibrationOffTheBusAndConvertsSamples) {
  BusMonitor m(MonitorConfig{});
  std::int64_t t = 1'700'000'000LL * 1'000'000'000LL;
  // Before the calibration is known: gauges only.
  FrameReport r = sample(m, t, {100, 0, 0, 0, 0, 0});
  EXPECT_NE(r.text.find("no calibration yet"), std::string::npos) << r.text;
  EXPECT_FALSE(m.calibrationKnown());
  bringUp(m, t);
  ASSERT_TRUE(m.calibrationKnown());
  t += 10 * kMs;
  r = sample(m, t, {1000, -500, 250, 3000, -7000, 12});
  // Fx = 2 * 1000 / 1000 N, Fy = 2 * -500 / 1000, Fz = 2 * 250 / 1000;
  // Tx = 2 * 3000 / 100000 N*m, Ty = 2 * -7000 / 100000, Tz = 2 * 12 / 100000.
  EXPECT_EQ(r.protocol, Protocol::kAti);
  EXPECT_NEAR(m.ati().wrench[0], 2.0, 1e-12);
  EXPECT_NEAR(m.ati().wrench[1], -1.0, 1e-12);
  EXPECT_NEAR(m.ati().wrench[2], 0.5, 1e-12);
  EXPECT_NEAR(m.ati().wrench[3], 0.06, 1e-12);
  EXPECT_NEAR(m.ati().wrench[4], -0.14, 1e-12);
  EXPECT_NEAR(m.ati().wrench[5], 0.00024, 1e-12);
  EXPECT_NE(r.text.find("F [+2.000 -1.000 +0.500] N"), std::string::npos) << r.text;
  EXPECT_NEAR(m.ati().last_latency_s, 0.3e-3, 1e-9);
  EXPECT_EQ(m.counters().ati_samples, 2u);
  EXPECT_EQ(m.counters().ati_malformed, 0u);
}

TEST(BusMonitor, AGivenCalibrationIsUsedFromTheFirstSample) {
  MonitorConfig c;
  drivers::ati::Calibration cal;
  cal.matrix[2][4] = -4.0f;  // Fz from SG4
  cal.counts_per_force = 2000;
  c.calibration = cal;
  BusMonitor m(c);
  std::int64_t t = kMs;
  sample(m, t, {0, 0, 0, 0, 500, 0});
  EXPECT_NEAR(m.ati().wrench[2], -1.0, 1e-12);  // -4 * 500 / 2000
}

TEST(BusMonitor, NamesStatusBitsSaturationAndMissingReplies) {
  BusMonitor m(MonitorConfig{});
  std::int64_t t = kMs;
  FrameReport r = sample(m, t, {0, 32767, 0, 0, 0, 0}, 0x8000 | 0x0040 | 0x0010);
  EXPECT_TRUE(hasAlarm(r, "saturated")) << r.text;
  EXPECT_TRUE(hasAlarm(r, "supply-high,bad-active-calibration,any-error")) << r.text;
  EXPECT_EQ(m.counters().ati_saturated, 1u);
  EXPECT_EQ(m.counters().ati_status_errors, 1u);

  // A request unanswered after 5 ms is said at once; its reply at 7 ms is late.
  t += 10 * kMs;
  m.feed(frame(0x200, {}), t);
  EXPECT_TRUE(m.advance(t + 4 * kMs).empty());
  const std::vector<std::string> alarms = m.advance(t + 6 * kMs);
  ASSERT_EQ(alarms.size(), 1u);
  EXPECT_NE(alarms[0].find("no reply"), std::string::npos);
  EXPECT_TRUE(m.advance(t + 6 * kMs + 1).empty());  // said once
  m.feed(frame(0x200, {0, 0, 0, 0, 0, 0, 0, 0}), t + 7 * kMs);
  r = m.feed(frame(0x201, {0, 0, 0, 0, 0, 0}), t + 7 * kMs);
  EXPECT_TRUE(hasAlarm(r, "late reply, 7.00 ms")) << r.text;
  EXPECT_EQ(m.counters().ati_late_replies, 1u);
  EXPECT_EQ(m.counters().ati_missing_replies, 0u);
  // A request followed by the next one without a reply: missing; so is the last at the end.
  t += 20 * kMs;
  m.feed(frame(0x200, {}), t);
  r = m.feed(frame(0x200, {}), t + 10 * kMs);
  EXPECT_TRUE(hasAlarm(r, "got no reply")) << r.text;
  EXPECT_EQ(m.counters().ati_missing_replies, 1u);
  EXPECT_FALSE(m.finish(t + 11 * kMs).empty());
  EXPECT_EQ(m.counters().ati_missing_replies, 2u);
}

TEST(BusMonitor, ASampleLaterThanOneAndAHalfPeriodsIsLate) {
  MonitorConfig c;
  c.sample_period_s = 0.010;
  BusMonitor m(c);
  std::int64_t t = kMs;
  sample(m, t, {0, 0, 0, 0, 0, 0});
  t += 10 * kMs;
  EXPECT_FALSE(hasAlarm(sample(m, t, {0, 0, 0, 0, 0, 0}), "late"));
  t += 14 * kMs;
  EXPECT_FALSE(hasAlarm(sample(m, t, {0, 0, 0, 0, 0, 0}), "late"));
  t += 16 * kMs;
  EXPECT_TRUE(hasAlarm(sample(m, t, {0, 0, 0, 0, 0, 0}), "late ATI sample"));
  EXPECT_EQ(m.counters().ati_late_samples, 1u);
}

TEST(BusMonitor, DecodesTheHandpieceDrive) {
  MonitorConfig c;
  c.node_id = 1;
  c.rpdo1_cob_id = 0x230;
  c.rated_torque_nm = 0.05;
  c.velocity_units_per_rpm = 2.0;
  BusMonitor m(c);
  std::int64_t t = kMs;
  // TPDO1: statusword 0x0627 (operation enabled), velocity 800 units = 400 rpm, torque -200 per mille = -10 mN*m.
  FrameReport r = m.feed(frame(0x181, {0x27, 0x06, 0x20, 0x03, 0x00, 0x00, 0x38, 0xFF}), t);
  EXPECT_EQ(r.protocol, Protocol::kCanopen);
  EXPECT_EQ(m.drive().cia402_state, "operation-enabled") << r.text;
  EXPECT_DOUBLE_EQ(m.drive().velocity_rpm, 400.0);
  EXPECT_DOUBLE_EQ(m.drive().torque_mNm, -10.0);
  // RPDO1 on its configured id: quick stop, target 0.
  r = m.feed(frame(0x230, {0x02, 0x00, 0x00, 0x00, 0x00, 0x00}), t += kMs);
  EXPECT_NE(r.text.find("quick stop"), std::string::npos) << r.text;
  // NMT start of node 1; heartbeat operational.
  r = m.feed(frame(0x000, {0x01, 0x01}), t += kMs);
  EXPECT_NE(r.text.find("node 1"), std::string::npos) << r.text;
  m.feed(frame(0x701, {0x05}), t += kMs);
  EXPECT_EQ(m.drive().nmt_state, "operational");
  // SDO write of the heartbeat time (2 bytes, 50 ms) and an abort reply.
  r = m.feed(frame(0x601, {0x2B, 0x17, 0x10, 0x00, 0x32, 0x00, 0x00, 0x00}), t += kMs);
  EXPECT_NE(r.text.find("0x1017:0 producer heartbeat time = 50 (2 bytes)"), std::string::npos) << r.text;
  r = m.feed(frame(0x581, {0x80, 0x17, 0x10, 0x00, 0x00, 0x00, 0x02, 0x06}), t += kMs);
  EXPECT_TRUE(hasAlarm(r, "SDO abort 0x1017:0: 0x06020000")) << r.text;
  EXPECT_EQ(m.counters().sdo_aborts, 1u);
  // An SDO request left unanswered past 100 ms.
  m.feed(frame(0x601, {0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0}), t += kMs);
  EXPECT_TRUE(m.advance(t + 90 * kMs).empty());
  EXPECT_EQ(m.advance(t + 150 * kMs).size(), 1u);
  EXPECT_EQ(m.counters().sdo_missing_replies, 1u);
  // EMCY 0x8130 (heartbeat error).
  r = m.feed(frame(0x081, {0x30, 0x81, 0x11, 0, 0, 0, 0, 0}), t += 200 * kMs);
  EXPECT_TRUE(hasAlarm(r, "0x8130 life guard or heartbeat error")) << r.text;
  EXPECT_EQ(m.counters().emergencies, 1u);
}

TEST(BusMonitor, LateTpdoAndHeartbeat) {
  MonitorConfig c;
  c.tpdo_period_s = 0.010;
  c.heartbeat_period_s = 0.050;
  BusMonitor m(c);
  std::int64_t t = kMs;
  const CanFrame tpdo = frame(0x181, {0x27, 0x00, 0, 0, 0, 0, 0, 0});
  m.feed(tpdo, t);
  m.feed(tpdo, t += 10 * kMs);
  m.feed(tpdo, t += 20 * kMs);
  EXPECT_EQ(m.counters().tpdo_late, 1u);
  m.feed(frame(0x701, {0x05}), t);
  m.feed(frame(0x701, {0x05}), t += 80 * kMs);
  EXPECT_EQ(m.counters().heartbeat_late, 1u);
}

TEST(BusMonitor, ErrorFramesFollowTheBusState) {
  BusMonitor m(MonitorConfig{});
  std::int64_t t = kMs;
  FrameReport r = m.feed(frame(CanFrame::kErrFlag | 0x004, {0, 0x20, 0, 0, 0, 0, 0, 0}), t);  // tx-passive
  EXPECT_EQ(r.protocol, Protocol::kErrorFrame);
  EXPECT_EQ(m.busState(), drivers::canerr::BusState::kErrorPassive);
  r = m.feed(frame(CanFrame::kErrFlag | 0x040, {0, 0, 0, 0, 0, 0, 0, 0}), t += kMs);  // bus-off
  EXPECT_EQ(m.busState(), drivers::canerr::BusState::kOff);
  EXPECT_NE(r.text.find("bus-off"), std::string::npos) << r.text;
  EXPECT_EQ(m.counters().error_frames, 2u);
  EXPECT_EQ(m.counters().bits, 0u);  // reports of the controller, not frames on the wire
}

TEST(BusMonitor, BusLoadFromTheBitsOnTheWire) {
  MonitorConfig c;
  c.bitrate = 250'000;
  BusMonitor m(c);
  // 101 frames of 53 bits, one every 10 ms, over 1 s: 100 intervals; mean
  // load = 101 * 53 / (1 s * 250000 bit/s).
  for (int i = 0; i <= 100; ++i) m.feed(frame(0x000 + 0, {}), static_cast<std::int64_t>(i) * 10 * kMs + kMs);
  EXPECT_NEAR(m.meanLoadPercent(), 100.0 * 101 * 53 / 250'000.0, 1e-9);
  // The last second holds the frames after t = 1 ms (100 of them).
  EXPECT_NEAR(m.recentLoadPercent(1001 * kMs), 100.0 * 100 * 53 / 250'000.0, 1e-9);
}

TEST(BusMonitor, GapsAgainstTheIdsOwnRhythm) {
  BusMonitor m(MonitorConfig{});
  std::int64_t t = kMs;
  for (int i = 0; i < 20; ++i) m.feed(frame(0x181, {0x27, 0, 0, 0, 0, 0, 0, 0}), t += 10 * kMs);
  const FrameReport r = m.feed(frame(0x181, {0x27, 0, 0, 0, 0, 0, 0, 0}), t += 60 * kMs);
  EXPECT_TRUE(hasAlarm(r, "gap on 0x181")) << r.text;
  EXPECT_EQ(m.ids().at(0x181).gaps, 1u);
  EXPECT_EQ(m.ids().at(0x181).max_interval_ns, 60 * kMs);
}

TEST(BusMonitor, UnknownAndForeignFramesAreCountedNotGuessed) {
  BusMonitor m(MonitorConfig{});
  EXPECT_EQ(m.feed(frame(0x3F0, {1}), kMs).protocol, Protocol::kUnknown);
  EXPECT_EQ(m.feed(frame(0x1234 | CanFrame::kEffFlag, {1}), 2 * kMs).protocol, Protocol::kUnknown);
  EXPECT_EQ(m.counters().unknown, 2u);
}
