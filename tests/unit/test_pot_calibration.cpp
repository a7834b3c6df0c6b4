// The pot calibration's least-squares line against values worked by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "dentibot/drivers/string_pot_calibration.h"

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
