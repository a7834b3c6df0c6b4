#include "dentibot/sim/ati_board.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstring>

namespace dentibot::sim {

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

namespace {

// INTERFACES.md 2: 11-bit ids (base_id << 4) | opcode, big-endian fields.
enum : std::uint8_t {
  kOpGauges = 0x0,          // -> op 0x0 (status, sg0, sg2, sg4), op 0x1 (sg1, sg3, sg5)
  kOpGaugesSecond = 0x1,
  kOpCalibrationRow = 0x2,  // axis -> ops 0x2, 0x3, 0x4, two float32 each
  kOpActiveCalibration = 0x6,
  kOpCountsPerUnit = 0x7,
  kOpUnitCodes = 0x8,
  kOpReset = 0xC,
};

std::uint8_t* bigEndian16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
  return p + 2;
}

std::uint8_t* bigEndian32(std::uint8_t* p, std::uint32_t v) {
  return bigEndian16(bigEndian16(p, static_cast<std::uint16_t>(v >> 16)), static_cast<std::uint16_t>(v));
}

std::uint8_t* bigEndianFloat(std::uint8_t* p, float v) {
  std::uint32_t bits = 0;
  static_assert(sizeof bits == sizeof v);
  std::memcpy(&bits, &v, sizeof bits);
  return bigEndian32(p, bits);
}

}  // namespace

void AtiBoard::send(std::uint8_t opcode, const std::uint8_t* data, std::uint8_t length) {
  hal::CanFrame f;
  f.id = (static_cast<std::uint32_t>(config_.base_id & 0x7F) << 4) | (opcode & 0x0F);
  f.len = length;
  std::memcpy(f.data, data, length);
  bus_.send(f);
}

void AtiBoard::answer(const hal::CanFrame& rq) {
  std::uint8_t d[8] = {};
  switch (rq.id & 0x0F) {
    case kOpGauges: {
      const std::array<std::int16_t, 6> sg = gaugesFor(wrench_S_);
      auto gauge = [&](std::size_t i) { return static_cast<std::uint16_t>(sg[i]); };
      bigEndian16(bigEndian16(bigEndian16(bigEndian16(d, config_.status_word), gauge(0)), gauge(2)), gauge(4));
      send(kOpGauges, d, 8);
      bigEndian16(bigEndian16(bigEndian16(d, gauge(1)), gauge(3)), gauge(5));
      send(kOpGaugesSecond, d, 6);
      break;
    }
    case kOpCalibrationRow:
      if (rq.len < 1 || rq.data[0] > 5) break;
      for (std::uint8_t k = 0; k < 3; ++k) {
        const auto& row = reported_.matrix[rq.data[0]];
        bigEndianFloat(bigEndianFloat(d, row[2 * k]), row[2 * k + 1]);
        send(static_cast<std::uint8_t>(kOpCalibrationRow + k), d, 8);
      }
      break;
    case kOpActiveCalibration:
      if (rq.len < 1 || rq.data[0] > 15) break;
      active_calibration_ = rq.data[0];
      send(kOpActiveCalibration, &active_calibration_, 1);  // the echo of the index
      break;
    case kOpCountsPerUnit:
      bigEndian32(bigEndian32(d, reported_.counts_per_force), reported_.counts_per_torque);
      send(kOpCountsPerUnit, d, 8);
      break;
    case kOpUnitCodes:
      d[0] = cal_.force_unit;
      d[1] = cal_.torque_unit;
      send(kOpUnitCodes, d, 2);
      break;
    case kOpReset:  // no response; the active calibration is slot 0 again
      active_calibration_ = 0;
      break;
    default:  // requests this board model does not answer
      break;
  }
}

void AtiBoard::process() {
  constexpr std::uint32_t kFlags = hal::CanFrame::kEffFlag | hal::CanFrame::kRtrFlag | hal::CanFrame::kErrFlag;
  hal::CanFrame rq;
  while (bus_.receive(rq, 0) == hal::CanIoResult::kOk) {
    if ((rq.id & kFlags) == 0 && ((rq.id >> 4) & 0x7F) == config_.base_id) answer(rq);
  }
}

}  // namespace dentibot::sim
