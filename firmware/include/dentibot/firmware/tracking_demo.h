// Closed-loop demonstration of the control core: the arm follows a moving
// patient through the PTM with the hybrid controller (scheme c), file in
// free air (no contact, zero wrench). Real solver, real controller, real
// twist mapping; the plant is sim/'s arm model and the slanted-circle patient
// motion. No heap use inside the loop.
#pragma once

#include <cstdint>
#include <cstdio>

namespace dentibot::firmware {

struct TrackingDemoConfig {
  double patient_speed = 0.0025;  // m/s
  double duration = 60.0;         // s
  double inner_rate_hz = 100.0;
  std::uint32_t seed = 1;
  double string_noise = 0.05e-3;  // m, uniform +- on each length before quantisation
  double string_resolution = 0.2e-3;  // m
  std::FILE* progress = nullptr;  // progress lines (a few per second of wall time at most)
  std::FILE* trace_csv = nullptr; // per-tick trace, optional
};

struct TrackingDemoResult {
  double rms_translation_error = 0.0;  // m, true tooth pose vs recorded
  double max_translation_error = 0.0;
  double rms_rotation_error = 0.0;     // rad
  double max_rotation_error = 0.0;
  double predicted_lag_error = 0.0;    // m, v / k_p
  std::uint32_t ptm_failures = 0;
  std::uint32_t ticks = 0;
  double max_condition = 0.0;          // of the arm Jacobian (scaled)
};

TrackingDemoResult runTrackingDemo(const TrackingDemoConfig& config);

}  // namespace dentibot::firmware
