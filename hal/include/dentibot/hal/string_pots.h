// The PTM's six string lengths in engineering units, with the raw counts
// they came from and the health of the read.
#pragma once

#include <array>

#include "dentibot/hal/adc_channels.h"

namespace dentibot::hal {

struct StringLengthSample {
  std::array<double, kAdcChannels> length_m{};       // string length, anchor to exit
  std::array<std::int32_t, kAdcChannels> counts{};   // as read
  SampleHealth health;
};

class StringPots {
 public:
  virtual ~StringPots() = default;
  virtual bool read(StringLengthSample& sample) = 0;
};

}  // namespace dentibot::hal
