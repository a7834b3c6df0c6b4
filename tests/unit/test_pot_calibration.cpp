// The pot calibration's least-squares line against values worked by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "dentibot/drivers/string_pot_calibration.h"

#include <climits>
#include <cstdint>

using dentibot::drivers::PotCalibrationPoint;

TEST(PotCalibration, FitsEachStringsLineWithItsResiduals) {
  // String 1 (index 0): exact line 40 mm + 11.5 mm/V. String 2: three points
  // (0, 50), (1, 61), (2, 71) mm: slope 10.5 mm/V, intercept 50.1667 mm,
  // residuals -0.1667, +0.3333, -0.1667 mm.
  const PotCalibrationPoint pts[] = {
      {0, 0.5, 0.04575}, {0, 2.5, 0.06875}, {1, 0.0, 0.050}, {1, 1.0, 0.061}, {1, 2.0, 0.071}, {2, 1.0, 0.05},
  };
  const auto f = dentibot::drivers::fitPotCalibration(pts, 6);
  ASSERT_TRUE(f[0].ok);
  EXPECT_NEAR(f[0].metres_per_volt, 11.5e-3, 1e-12);
  EXPECT_NEAR(f[0].fixed_length_m, 40e-3, 1e-12);
  EXPECT_NEAR(f[0].max_residual_m, 0.0, 1e-12);
  ASSERT_TRUE(f[1].ok);
  EXPECT_NEAR(f[1].metres_per_volt, 10.5e-3, 1e-12);
  EXPECT_NEAR(f[1].fixed_length_m, 50.1666667e-3, 1e-9);
  EXPECT_NEAR(f[1].max_residual_m, 0.3333333e-3, 1e-9);
  EXPECT_NEAR(f[1].rms_residual_m, std::sqrt((2 * 0.1666667 * 0.1666667 + 0.3333333 * 0.3333333) / 3) * 1e-3, 1e-9);
  EXPECT_FALSE(f[2].ok);  // one point
  EXPECT_EQ(f[2].points, 1);
  EXPECT_FALSE(f[3].ok);  // none
}

namespace {
struct FakeAdc final : dentibot::hal::AdcChannels {
  dentibot::hal::AdcSample next;
  bool fresh = true;
  bool read(dentibot::hal::AdcSample& s) override {
    s = next;
    return fresh;
  }
};
}  // namespace

TEST(StringPotDriver, CountsPlusOffsetCannotOverflow) {
  using namespace dentibot;
  FakeAdc adc;
  adc.next.volts_per_count = 1e-3;
  adc.next.counts = {100, 100, 100, 100, 100, 100};
  adc.next.health.status = hal::DeviceStatus::kOk;
  adc.next.health.sequence = 1;
  drivers::StringPotCalibration cal;
  cal.min_valid_count = 0;
  cal.max_valid_count = INT32_MAX;
  for (auto& ch : cal.channel) ch = {0.05, 0.01};
  drivers::StringPotDriver pots(adc, cal);
  hal::StringLengthSample s;
  ASSERT_TRUE(pots.read(s));
  EXPECT_NEAR(s.length_m[0], 0.05 + 0.01 * 0.1, 1e-12);
  // counts near the top of the 32-bit range plus a positive offset: was
  // signed overflow (undefined), now an invalid, saturated sample.
  adc.next.counts[2] = INT32_MAX - 5;
  adc.next.offset = 100;
  adc.next.health.sequence = 2;
  EXPECT_FALSE(pots.read(s));
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kInvalid);
}

TEST(StringPotDriver, NoNewScanIsNoDataAndAFailingAdcATransportError) {
  using namespace dentibot;
  FakeAdc adc;
  adc.next.volts_per_count = 1e-3;
  adc.next.health.status = hal::DeviceStatus::kNoData;  // a buffered ADC between two scans
  adc.fresh = false;
  drivers::StringPotCalibration cal;
  drivers::StringPotDriver pots(adc, cal);
  hal::StringLengthSample s;
  EXPECT_FALSE(pots.read(s));
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kNoData);
  EXPECT_EQ(s.health.error_count, 0u);
  adc.next.health.status = hal::DeviceStatus::kTransportError;  // the sysfs read failed
  EXPECT_FALSE(pots.read(s));
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kTransportError);
}
