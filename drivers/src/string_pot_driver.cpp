#include "dentibot/drivers/string_pot_driver.h"

namespace dentibot::drivers {

bool stringLengthsFromCounts(const StringPotCalibration& cal, const hal::AdcSample& adc,
                             std::array<double, hal::kAdcChannels>& length_m) {
  bool ok = true;
  for (std::size_t i = 0; i < hal::kAdcChannels; ++i) {
    const std::int32_t c = adc.counts[i];
    if (c < cal.min_valid_count || c > cal.max_valid_count) ok = false;
    const double volts = static_cast<double>(c + adc.offset) * adc.volts_per_count;
    length_m[i] = cal.channel[i].fixed_length_m + cal.channel[i].metres_per_volt * volts;
  }
  return ok;
}

bool StringPotDriver::read(hal::StringLengthSample& sample) {
  hal::AdcSample adc;
  if (!adc_.read(adc)) {
    sample.health.status = hal::DeviceStatus::kTransportError;
    ++sample.health.error_count;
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
