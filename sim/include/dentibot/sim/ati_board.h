// Simulated ATI NETCANOEM board with its transducer: answers the protocol of
// INTERFACES.md 2 on a hal::CanBus with real frames, encoded here from the
// interface description (not with the driver's codec, drivers/ati_netcan_codec.h,
// so that a mistake shared by both sides cannot cancel out). Gauge counts come from
// the true wrench at the sensor origin in {S}: sg = C^-1 (ft * counts per
// unit) + gauge bias + noise, rounded and clipped to int16 (clipping is
// saturation). C is stored as float32, as the board sends it.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/control/spatial.h"
#include "dentibot/hal/can_bus.h"
#include "dentibot/sim/xorshift.h"

namespace dentibot::sim {

// What the board holds and reports of its transducer's calibration: the
// matrix as float32 (rows Fx..Tz, columns SG0..SG5), counts per unit and the
// unit codes (force 2 = N, torque 3 = N*m).
struct AtiBoardCalibration {
  std::array<std::array<float, 6>, 6> matrix{};
  std::uint32_t counts_per_force = 1000000;
  std::uint32_t counts_per_torque = 1000000;
  std::uint8_t force_unit = 2;
  std::uint8_t torque_unit = 3;
};

struct AtiBoardConfig {
  std::uint8_t base_id = 0x20;  // the board's default (7 bits)
  double newton_per_count = 0.002;        // force resolution of one gauge count (via C)
  double newton_metre_per_count = 3e-5;   // torque
  std::array<double, 6> gauge_bias{};     // counts
  double force_noise = 0.0;               // N, standard deviation per axis
  double torque_noise = 0.0;              // N*m
  std::uint16_t status_word = 0;
  std::uint64_t seed = 1;
};

class AtiBoard {
 public:
  AtiBoard(hal::CanBus& bus, const AtiBoardConfig& config);

  // Plant side: the wrench on the transducer now (about the origin of {S}).
  void setTrueWrench(const control::Wrench& wrench_S) { wrench_S_ = wrench_S; }
  // Answer every request waiting on the bus.
  void process();
  // The gauges the board would report for a wrench (noise included).
  std::array<std::int16_t, 6> gaugesFor(const control::Wrench& wrench_S);

  const AtiBoardCalibration& calibration() const { return cal_; }
  // Fault seams: what the board reports of its calibration (the gauges it
  // sends keep following the true one).
  void setReportedRow(int row, float value);           // every coefficient of the row
  void setReportedCountsPerUnit(std::uint32_t per_force, std::uint32_t per_torque);
  void setStatusWord(std::uint16_t s) { config_.status_word = s; }
  // Power-on state after a reset (a brown-out, a watchdog): the active
  // calibration is slot 0 again. Its silence while it boots is the bus's
  // to model (the plant drops its frames meanwhile).
  void restart() { active_calibration_ = 0; }

 private:
  void answer(const hal::CanFrame& request);
  void send(std::uint8_t opcode, const std::uint8_t* data, std::uint8_t length);

  hal::CanBus& bus_;
  AtiBoardConfig config_;
  AtiBoardCalibration cal_;
  AtiBoardCalibration reported_;  // as sent on the bus
  control::Mat6 inverse_;  // of the float32 matrix, counts -> gauges
  control::Wrench wrench_S_;
  Xorshift64Star rng_;
  std::uint8_t active_calibration_ = 0;
};

}  // namespace dentibot::sim
