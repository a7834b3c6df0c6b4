// Health and timing that travel with every sample read through the HAL.
// Times are nanoseconds of the executive's monotonic clock (hal/clock.h).
#pragma once

#include <cstdint>

namespace dentibot::hal {

using TimeNs = std::int64_t;

enum class DeviceStatus : std::uint8_t {
  kOk = 0,
  kNoData,         // nothing new since the last read
  kStale,          // data older than the device's deadline
  kDeviceError,    // the device reports an error (status word, error reply)
  kTransportError, // socket/bus/fd failure
  kInvalid,        // decoded but unusable (saturated, non-finite, out of range)
  kNotStarted,
};
const char* toString(DeviceStatus status);

struct SampleHealth {
  DeviceStatus status = DeviceStatus::kNotStarted;
  TimeNs stamp_ns = 0;           // when the sample was taken (device or receive time)
  std::uint32_t sequence = 0;    // increments with every new sample
  std::uint32_t error_count = 0; // cumulative transport/decode errors
  std::uint32_t dropped = 0;     // cumulative samples known to be lost

  bool ok() const { return status == DeviceStatus::kOk; }
  TimeNs ageNs(TimeNs now_ns) const { return now_ns - stamp_ns; }
};

}  // namespace dentibot::hal
