// String potentiometers of the PTM read through an ADC (hal::AdcChannels).
// Each channel: volts = (counts + offset) * volts_per_count (the ADC's IIO
// scale), then a linear pot calibration length = fixed_length + gain * volts,
// where fixed_length is the extension string plus the pot's retracted length
// and gain the pot's mm per volt (from a two-point calibration on the bench).
// Readings outside the ADC's range or older than max_age are flagged.
//
// Units: m, V, ns.
#pragma once

#include <array>

#include "dentibot/hal/adc_channels.h"
#include "dentibot/hal/string_pots.h"

namespace dentibot::drivers {

struct StringPotChannelCalibration {
  double fixed_length_m = 0.0;
  double metres_per_volt = 0.0;
};

struct StringPotCalibration {
  std::array<StringPotChannelCalibration, hal::kAdcChannels> channel{};
  std::int32_t min_valid_count = 0;
  std::int32_t max_valid_count = 4095;
};

// Pure conversion of one ADC scan; returns false when a count is outside
// [min_valid_count, max_valid_count] (open or shorted pot).
bool stringLengthsFromCounts(const StringPotCalibration& cal, const hal::AdcSample& adc,
                             std::array<double, hal::kAdcChannels>& length_m);

class StringPotDriver final : public hal::StringPots {
 public:
  StringPotDriver(hal::AdcChannels& adc, const StringPotCalibration& cal) : adc_(adc), cal_(cal) {}
  bool read(hal::StringLengthSample& sample) override;
  std::uint32_t invalidScans() const { return invalid_scans_; }

 private:
  hal::AdcChannels& adc_;
  StringPotCalibration cal_;
  std::uint32_t invalid_scans_ = 0;
  std::uint32_t last_sequence_ = 0;
  bool have_sequence_ = false;
};

}  // namespace dentibot::drivers
