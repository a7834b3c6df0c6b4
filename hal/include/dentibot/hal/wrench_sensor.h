// Six-axis force/torque sensor (ATI Mini40 behind a NETCANOEM board): raw
// strain gauges, the board's status word and the calibrated wrench in the
// sensor frame {S}, before gravity compensation.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/hal/sample_health.h"

namespace dentibot::hal {

struct WrenchSample {
  std::array<std::int16_t, 6> gauges{};  // sg0..sg5 as sent on the bus
  std::uint16_t status_word = 0;         // ATI status bits (bit 15: any error)
  std::array<double, 3> force_S{};       // N
  std::array<double, 3> torque_S{};      // N*m
  bool saturated = false;                // a gauge at -32768 or +32767
  SampleHealth health;
};

class WrenchSensor {
 public:
  virtual ~WrenchSensor() = default;
  // Latest complete sample; non-blocking (the driver polls the bus).
  virtual bool read(WrenchSample& sample) = 0;
  // Start a new measurement (the request frame); the answer arrives later.
  virtual bool requestSample() = 0;
};

}  // namespace dentibot::hal
