// The string pots' voltage -> length calibration (the bench procedure of
// `dentibot calibrate pots`): for each string, readings (V) at known lengths
// fitted by least squares to length = fixed_length + metres_per_volt * V,
// with the residuals. Pure; runs at the bench, not in the loop.
#pragma once

#include <array>
#include <cstddef>

#include "dentibot/drivers/string_pot_driver.h"

namespace dentibot::drivers {

struct PotCalibrationPoint {
  int string = 0;       // 0..5
  double volts = 0.0;
  double length_m = 0.0;
};

struct PotFit {
  int points = 0;
  double fixed_length_m = 0.0;
  double metres_per_volt = 0.0;
  double rms_residual_m = 0.0;
  double max_residual_m = 0.0;
  bool ok = false;  // at least two distinct voltages
};

std::array<PotFit, hal::kAdcChannels> fitPotCalibration(const PotCalibrationPoint* points, std::size_t count);

}  // namespace dentibot::drivers
