// ATI NETCANOEM codec against frames built by hand from the protocol table
// (INTERFACES.md 2).
#include <gtest/gtest.h>

#include "dentibot/drivers/ati_netcan_codec.h"

using namespace dentibot;
using namespace dentibot::drivers::ati;

TEST(AtiCodec, IdsAndRequests) {
  EXPECT_EQ(frameId(0x20, kReadGauges), 0x200u);
  EXPECT_EQ(frameId(0x20, kUnitCodes), 0x208u);
  EXPECT_EQ(opcodeOf(0x203), kReadCalibrationRow + 1);
  EXPECT_EQ(baseIdOf(0x20F), 0x20);
  const hal::CanFrame r = request(0x20, kReadCalibrationRow, 4);
  EXPECT_EQ(r.id, 0x202u);
  EXPECT_EQ(r.len, 1);
  EXPECT_EQ(r.data[0], 4);
  EXPECT_EQ(request(0x21, kReadGauges).len, 0);
}

TEST(AtiCodec, AssemblesTwoFramesBigEndian) {
  // status 0x0000; sg0 = 100 (0x0064), sg2 = -100 (0xFF9C), sg4 = 0; sg1 = 1, sg3 = -2, sg5 = 32000.
  hal::CanFrame a;
  a.id = 0x200;
  a.len = 8;
  const std::uint8_t da[8] = {0x00, 0x00, 0x00, 0x64, 0xFF, 0x9C, 0x00, 0x00};
  std::copy(da, da + 8, a.data);
  hal::CanFrame b;
  b.id = 0x201;
  b.len = 6;
  const std::uint8_t db[6] = {0x00, 0x01, 0xFF, 0xFE, 0x7D, 0x00};
  std::copy(db, db + 6, b.data);
  GaugeAssembler as;
  GaugeSample s;
  EXPECT_FALSE(as.feed(a, s));
  ASSERT_TRUE(as.feed(b, s));
  EXPECT_EQ(s.status, 0);
  EXPECT_EQ(s.sg, (std::array<std::int16_t, 6>{100, 1, -100, -2, 0, 32000}));
  EXPECT_FALSE(s.saturated);
  // A second frame without a first is malformed, not a sample.
  EXPECT_FALSE(as.feed(b, s));
  EXPECT_EQ(as.malformed(), 1u);
  // Saturation: a gauge at +32767.
  a.data[6] = 0x7F;
  a.data[7] = 0xFF;
  as.feed(a, s);
  ASSERT_TRUE(as.feed(b, s));
  EXPECT_TRUE(s.saturated);
}

TEST(AtiCodec, HalvesOfTwoAnswersAreNeverOneSample) {
  // The frames of each answer swapped (a reordering bus, a lost first
  // frame): b1 a1 | b2 a2 would pair a1 with b2, the gauges 0, 2, 4 of one
  // measurement with 1, 3, 5 of the next. By their receive stamps, a1 and
  // b2 are an answer apart (10 ms), not back to back.
  auto first = [](hal::TimeNs t, std::int16_t v) {
    hal::CanFrame f;
    f.id = 0x200;
    f.len = 8;
    f.data[3] = static_cast<std::uint8_t>(v);
    f.stamp_ns = t;
    return f;
  };
  auto second = [](hal::TimeNs t, std::int16_t v) {
    hal::CanFrame f;
    f.id = 0x201;
    f.len = 6;
    f.data[1] = static_cast<std::uint8_t>(v);
    f.stamp_ns = t;
    return f;
  };
  GaugeAssembler as;
  GaugeSample s;
  const hal::TimeNs t0 = 5'000'000'000;
  for (int k = 0; k < 4; ++k) {
    const hal::TimeNs t = t0 + k * 10'000'000;
    EXPECT_FALSE(as.feed(second(t, static_cast<std::int16_t>(k)), s)) << k;
    EXPECT_FALSE(as.feed(first(t + 20'000, static_cast<std::int16_t>(k)), s)) << k;
  }
  EXPECT_EQ(as.malformed(), 4u);  // every second frame refused: no first before it, or one an answer earlier
  // Back to back (0.12 ms) they are one answer, as before.
  as.feed(first(t0 + 100'000'000, 7), s);
  ASSERT_TRUE(as.feed(second(t0 + 100'120'000, 9), s));
  EXPECT_EQ(s.sg[0], 7);
  EXPECT_EQ(s.sg[1], 9);
  // Without receive stamps (a transport that gives none) nothing is judged by time.
  as.feed(first(0, 1), s);
  EXPECT_TRUE(as.feed(second(0, 2), s));
}

TEST(AtiCodec, FloatsAndUnits) {
  std::uint8_t p[4];
  writeF32(p, 1.5f);  // IEEE-754: 0x3FC00000
  EXPECT_EQ(p[0], 0x3F);
  EXPECT_EQ(p[1], 0xC0);
  EXPECT_EQ(readF32(p), 1.5f);
  EXPECT_DOUBLE_EQ(forceUnitToNewton(1), 4.4482216152605);
  EXPECT_DOUBLE_EQ(torqueUnitToNewtonMetre(4), 0.001);
  EXPECT_EQ(forceUnitToNewton(9), 0.0);
}

TEST(AtiCodec, GaugesToWrenchByHand) {
  Calibration cal;
  cal.matrix[0] = {2.0f, 0, 0, 0, 0, 0};      // Fx = 2 sg0
  cal.matrix[5] = {0, 0, 0, 0, 0, 4.0f};      // Tz = 4 sg5
  cal.counts_per_force = 1000;
  cal.counts_per_torque = 2000;
  cal.force_unit = 1;   // lbf
  cal.torque_unit = 4;  // N*mm
  std::array<double, 6> ft{};
  gaugesToWrench(cal, {110, 0, 0, 0, 0, 500}, {10, 0, 0, 0, 0, 0}, ft);
  EXPECT_NEAR(ft[0], 2.0 * 100 / 1000 * 4.4482216152605, 1e-12);  // 0.2 lbf
  EXPECT_NEAR(ft[5], 4.0 * 500 / 2000 * 0.001, 1e-15);            // 1 N*mm
  EXPECT_EQ(ft[1], 0.0);
}
