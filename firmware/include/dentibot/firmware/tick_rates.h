// The executive's tick, defined once for both composition roots: the inner
// loop's rate and the outer loop's divider give the controller's periods,
// the executive's period and the data-age limit (two ticks); the roots take
// the Meca500's monitoring interval (one record per tick) from period().
#pragma once

#include <cmath>
#include <cstdint>

#include "dentibot/firmware/controller_app.h"
#include "dentibot/firmware/executive.h"

namespace dentibot::firmware {

struct TickRates {
  double inner_hz = 100.0;
  int outer_divider = 5;
  double period() const { return 1.0 / inner_hz; }                                   // s
  std::int64_t periodNs() const { return static_cast<std::int64_t>(std::llround(1e9 / inner_hz)); }
};

// The published 20 Hz outer loop at an inner rate of 100 or 1000 Hz.
inline TickRates publishedRatesAt(double inner_hz) {
  return TickRates{inner_hz, static_cast<int>(std::lround(0.05 * inner_hz))};
}

inline void applyRates(const TickRates& r, ControllerConfig& controller, ExecutiveConfig& executive) {
  controller.params.inner_period = r.period();
  controller.params.outer_period = r.outer_divider / r.inner_hz;
  controller.supervisor.max_data_age_ns = static_cast<std::int64_t>(std::llround(2 * r.period() * 1e9));
  executive.period_ns = r.periodNs();
  executive.outer_divider = r.outer_divider;
}

}  // namespace dentibot::firmware
