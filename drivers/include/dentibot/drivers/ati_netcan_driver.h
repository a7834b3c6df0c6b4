// ATI force/torque sensor behind a NETCANOEM board, as hal::WrenchSensor on
// a hal::CanBus. An explicit state machine:
//   reset -> configure (set active calibration) -> read counts per unit,
//   unit codes and the six calibration rows -> verify -> run.
// Every step waits for its answer up to a deadline of ticks; a missing
// answer or too many missing samples in run escalates to a re-init, counted.
// The board resets its active calibration to slot 0 after a reset, so the
// configuration is read again after every re-init. In run: one request per
// tick; read() drains the bus without blocking and converts the latest
// complete sample; the status word (bit 15) and saturated gauges mark the
// sample unusable.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/drivers/ati_netcan_codec.h"
#include "dentibot/hal/clock.h"
#include "dentibot/hal/wrench_sensor.h"

namespace dentibot::drivers {

struct AtiDriverConfig {
  std::uint8_t base_id = ati::kDefaultBaseId;
  std::uint8_t calibration_index = 0;
  int answer_timeout_ticks = 3;   // per configuration step
  int max_missed_samples = 5;     // consecutive, in run, before re-init
  // What the board reports of its calibration must be plausible before any
  // sample is: counts per unit within [1, 1e9], every matrix coefficient
  // finite, no row all zero, and a full scale (32767 counts through each
  // row) within these bounds, in N and N*m.
  double min_full_scale_force = 1.0, max_full_scale_force = 20000.0;
  double min_full_scale_torque = 0.01, max_full_scale_torque = 2000.0;
};

class AtiNetCanDriver final : public hal::WrenchSensor {
 public:
  enum class State : std::uint8_t { kReset, kSetCalibration, kReadCounts, kReadUnits, kReadMatrix, kRun };

  AtiNetCanDriver(hal::CanBus& bus, const hal::Clock& clock, const AtiDriverConfig& config);

  bool read(hal::WrenchSample& sample) override;
  bool requestSample() override;

  State state() const { return state_; }
  // Why the last configuration was refused ("" when none was).
  const char* lastProblem() const { return problem_; }
  std::uint32_t reinits() const { return reinits_; }
  const ati::Calibration& calibration() const { return cal_; }
  // Gauge counts subtracted before the calibration matrix (a tare).
  void setGaugeBias(const std::array<double, 6>& bias) { bias_ = bias; }

 private:
  void poll();
  void handle(const hal::CanFrame& f);
  void startStep(State s);
  void reinit();

  hal::CanBus& bus_;
  const hal::Clock& clock_;
  AtiDriverConfig cfg_;
  State state_ = State::kReset;
  int wait_ticks_ = 0;
  int row_ = 0;
  int row_part_ = 0;
  bool step_done_ = false;
  int missed_ = 0;
  bool awaiting_sample_ = false;
  ati::Calibration cal_;
  std::array<double, 6> bias_{};
  ati::GaugeAssembler assembler_;
  hal::WrenchSample latest_;
  bool fresh_ = false;
  std::uint32_t reinits_ = 0;
  const char* problem_ = "";
  bool calibrationPlausible();
};

}  // namespace dentibot::drivers
