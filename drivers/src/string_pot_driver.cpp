#include "dentibot/drivers/string_pot_driver.h"

#include <cmath>
#include <cstdint>

namespace dentibot::drivers {

bool stringLengthsFromCounts(const StringPotCalibration& cal, const hal::AdcSample& adc,
                             std::array<double, hal::kAdcChannels>& length_m) {
  bool ok = std::isfinite(adc.volts_per_count) && adc.volts_per_count > 0.0;
  for (std::size_t i = 0; i < hal::kAdcChannels; ++i) {
    const std::int32_t c = adc.counts[i];
    if (c < cal.min_valid_count || c > cal.max_valid_count) ok = false;
    // In 64 bits: counts + offset cannot overflow; beyond the 32-bit range
    // (no ADC has that) the sample is saturated and invalid.
    std::int64_t sum = static_cast<std::int64_t>(c) + adc.offset;
    if (sum > INT32_MAX || sum < INT32_MIN) {
      ok = false;
      sum = sum > 0 ? INT32_MAX : INT32_MIN;
    }
    const double volts = static_cast<double>(sum) * adc.volts_per_count;
    length_m[i] = cal.channel[i].fixed_length_m + cal.channel[i].metres_per_volt * volts;
    if (!std::isfinite(length_m[i])) ok = false;
  }
  return ok;
}

bool StringPotDriver::read(hal::StringLengthSample& sample) {
  hal::AdcSample adc;
  if (!adc_.read(adc)) {
    // No new scan (a buffered ADC between scans), or the ADC's own failure.
    const hal::DeviceStatus st = adc.health.status;
    const bool failed = st == hal::DeviceStatus::kTransportError || st == hal::DeviceStatus::kDeviceError ||
                        st == hal::DeviceStatus::kInvalid;
    sample.health.status = failed ? st : st == hal::DeviceStatus::kNotStarted ? st : hal::DeviceStatus::kNoData;
    if (failed) ++sample.health.error_count;
    return false;
  }
  sample.counts = adc.counts;
  sample.health = adc.health;
  if (have_sequence_ && adc.health.sequence == last_sequence_) sample.health.status = hal::DeviceStatus::kNoData;
  last_sequence_ = adc.health.sequence;
  have_sequence_ = true;
  if (!stringLengthsFromCounts(cal_, adc, sample.length_m)) {
    ++invalid_scans_;
    sample.health.status = hal::DeviceStatus::kInvalid;
    return false;
  }
  return sample.health.status == hal::DeviceStatus::kOk;
}

}  // namespace dentibot::drivers
