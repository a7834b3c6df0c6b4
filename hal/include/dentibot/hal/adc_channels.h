// Raw ADC counts of the six string potentiometers (Linux IIO: in_voltageN_raw
// with in_voltage_scale and offset). The voltage-to-length calibration lives
// in the PTM driver; the HAL carries counts and the ADC's own scaling.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/hal/sample_health.h"

namespace dentibot::hal {

constexpr int kAdcChannels = 6;

struct AdcSample {
  std::array<std::int32_t, kAdcChannels> counts{};
  double volts_per_count = 0.0;  // IIO scale (mV in sysfs, converted to V)
  std::int32_t offset = 0;       // IIO offset, added to counts before scaling
  SampleHealth health;
};

class AdcChannels {
 public:
  virtual ~AdcChannels() = default;
  // Latest conversion of all channels (one scan); non-blocking.
  virtual bool read(AdcSample& sample) = 0;
};

}  // namespace dentibot::hal
