#include "dentibot/sim/ati_board.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace dentibot::sim {

using namespace drivers::ati;

AtiBoard::AtiBoard(hal::CanBus& bus, const AtiBoardConfig& config)
    : bus_(bus), config_(config), rng_(config.seed * 0x9E3779B97F4A7C15ULL + 0xA0761D6478BD642FULL) {
  // A fixed, well-conditioned coupling between gauges and axes (a strain
  // gauge transducer's matrix is dense), scaled so that one gauge count is
  // newton_per_count / newton_metre_per_count.
  control::Mat6 mix;
  mix << 0.92, -0.21, 0.05, 0.18, -0.07, 0.11,  //
      0.17, 0.89, -0.12, 0.06, 0.22, -0.04,     //
      -0.05, 0.08, 0.95, -0.13, 0.04, 0.19,     //
      0.12, -0.03, 0.16, 0.90, -0.18, 0.07,     //
      -0.09, 0.14, 0.02, 0.21, 0.93, -0.15,     //
      0.06, -0.17, 0.09, -0.05, 0.12, 0.91;
  cal_.counts_per_force = 1000000;
  cal_.counts_per_torque = 1000000;
  cal_.force_unit = 2;   // N
  cal_.torque_unit = 3;  // N*m
  control::Mat6 C;
  for (int r = 0; r < 6; ++r) {
    const double scale = (r < 3 ? config_.newton_per_count * cal_.counts_per_force
                                : config_.newton_metre_per_count * cal_.counts_per_torque);
    for (int c = 0; c < 6; ++c) {
      const auto f = static_cast<float>(mix(r, c) * scale);
      cal_.matrix[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)] = f;
      C(r, c) = static_cast<double>(f);
    }
  }
  inverse_ = C.inverse();
  reported_ = cal_;
}

void AtiBoard::setReportedRow(int row, float value) {
  if (row < 0 || row > 5) return;
  for (float& c : reported_.matrix[static_cast<std::size_t>(row)]) c = value;
}

void AtiBoard::setReportedCountsPerUnit(std::uint32_t per_force, std::uint32_t per_torque) {
  reported_.counts_per_force = per_force;
  reported_.counts_per_torque = per_torque;
}

std::array<std::int16_t, 6> AtiBoard::gaugesFor(const control::Wrench& w) {
  control::Vec6 counts;
  for (int i = 0; i < 3; ++i) {
    counts[i] = (w.f[i] + config_.force_noise * rng_.gaussian()) * cal_.counts_per_force;
    counts[i + 3] = (w.tau[i] + config_.torque_noise * rng_.gaussian()) * cal_.counts_per_torque;
  }
  const control::Vec6 g = inverse_ * counts;
  std::array<std::int16_t, 6> sg{};
  for (std::size_t i = 0; i < 6; ++i) {
    const double v = std::round(g[static_cast<int>(i)] + config_.gauge_bias[i]);
    sg[i] = static_cast<std::int16_t>(std::clamp(v, -32768.0, 32767.0));
  }
  return sg;
}

void AtiBoard::process() {
  hal::CanFrame rq;
  while (bus_.receive(rq, 0) == hal::CanIoResult::kOk) {
    if ((rq.id & (hal::CanFrame::kEffFlag | hal::CanFrame::kRtrFlag | hal::CanFrame::kErrFlag)) != 0) continue;
    if (baseIdOf(rq.id) != config_.base_id) continue;
    const std::uint8_t op = opcodeOf(rq.id);
    hal::CanFrame a;
    switch (op) {
      case kReadGauges: {
        const std::array<std::int16_t, 6> sg = gaugesFor(wrench_S_);
        a.id = frameId(config_.base_id, kReadGauges);
        a.len = 8;
        writeU16(&a.data[0], config_.status_word);
        writeU16(&a.data[2], static_cast<std::uint16_t>(sg[0]));
        writeU16(&a.data[4], static_cast<std::uint16_t>(sg[2]));
        writeU16(&a.data[6], static_cast<std::uint16_t>(sg[4]));
        bus_.send(a);
        hal::CanFrame b;
        b.id = frameId(config_.base_id, kGaugesSecond);
        b.len = 6;
        writeU16(&b.data[0], static_cast<std::uint16_t>(sg[1]));
        writeU16(&b.data[2], static_cast<std::uint16_t>(sg[3]));
        writeU16(&b.data[4], static_cast<std::uint16_t>(sg[5]));
        bus_.send(b);
        break;
      }
      case kReadCalibrationRow: {
        if (rq.len < 1 || rq.data[0] > 5) break;
        const auto& row = reported_.matrix[rq.data[0]];
        for (std::uint8_t k = 0; k < 3; ++k) {
          hal::CanFrame f;
          f.id = frameId(config_.base_id, static_cast<std::uint8_t>(kReadCalibrationRow + k));
          f.len = 8;
          writeF32(&f.data[0], row[2 * k]);
          writeF32(&f.data[4], row[2 * k + 1]);
          bus_.send(f);
        }
        break;
      }
      case kSetActiveCalibration:
        if (rq.len >= 1 && rq.data[0] < 16) {
          active_calibration_ = rq.data[0];
          a.id = rq.id;
          a.len = 1;
          a.data[0] = active_calibration_;
          bus_.send(a);
        }
        break;
      case kCountsPerUnit:
        a.id = rq.id;
        a.len = 8;
        writeU32(&a.data[0], reported_.counts_per_force);
        writeU32(&a.data[4], reported_.counts_per_torque);
        bus_.send(a);
        break;
      case kUnitCodes:
        a.id = rq.id;
        a.len = 2;
        a.data[0] = cal_.force_unit;
        a.data[1] = cal_.torque_unit;
        bus_.send(a);
        break;
      case kReset:
        active_calibration_ = 0;
        break;
      default:
        break;
    }
  }
}

}  // namespace dentibot::sim
