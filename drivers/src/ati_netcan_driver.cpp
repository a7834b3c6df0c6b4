#include "dentibot/drivers/ati_netcan_driver.h"

#include <cmath>

namespace dentibot::drivers {

using namespace ati;

AtiNetCanDriver::AtiNetCanDriver(hal::CanBus& bus, const hal::Clock& clock, const AtiDriverConfig& config)
    : bus_(bus), clock_(clock), cfg_(config) {
  latest_.health.status = hal::DeviceStatus::kNotStarted;
}

void AtiNetCanDriver::startStep(State s) {
  state_ = s;
  wait_ticks_ = 0;
  step_done_ = false;
  switch (s) {
    case State::kReset:
      break;
    case State::kSetCalibration:
      bus_.send(request(cfg_.base_id, kSetActiveCalibration, cfg_.calibration_index));
      break;
    case State::kReadCounts:
      bus_.send(request(cfg_.base_id, kCountsPerUnit));
      break;
    case State::kReadUnits:
      bus_.send(request(cfg_.base_id, kUnitCodes));
      break;
    case State::kReadMatrix:
      row_part_ = 0;
      bus_.send(request(cfg_.base_id, kReadCalibrationRow, static_cast<std::uint8_t>(row_)));
      break;
    case State::kRun:
      missed_ = 0;
      awaiting_sample_ = false;
      break;
  }
}

bool AtiNetCanDriver::calibrationPlausible() {
  const double fu = forceUnitToNewton(cal_.force_unit), tu = torqueUnitToNewtonMetre(cal_.torque_unit);
  for (std::size_t r = 0; r < 6; ++r) {
    double sum = 0;
    for (float c : cal_.matrix[r]) {
      if (!std::isfinite(c)) {
        problem_ = "a calibration coefficient is not finite";
        return false;
      }
      sum += std::fabs(static_cast<double>(c));
    }
    if (sum == 0.0) {
      problem_ = "a calibration row is all zero";
      return false;
    }
    const double full = r < 3 ? 32767.0 * sum / cal_.counts_per_force * fu : 32767.0 * sum / cal_.counts_per_torque * tu;
    const bool ok = r < 3 ? full >= cfg_.min_full_scale_force && full <= cfg_.max_full_scale_force
                          : full >= cfg_.min_full_scale_torque && full <= cfg_.max_full_scale_torque;
    if (!ok) {
      problem_ = "implausible full scale (calibration matrix or counts per unit)";
      return false;
    }
  }
  return true;
}

void AtiNetCanDriver::reinit() {
  ++reinits_;
  latest_.health.status = hal::DeviceStatus::kNotStarted;
  state_ = State::kReset;
}

void AtiNetCanDriver::handle(const hal::CanFrame& f) {
  if ((f.id & hal::CanFrame::kErrFlag) != 0) {
    ++latest_.health.error_count;
    return;
  }
  // The board speaks 11-bit data frames only: an extended id or a remote
  // request is no answer of it.
  if ((f.id & (hal::CanFrame::kEffFlag | hal::CanFrame::kRtrFlag)) != 0) {
    ++latest_.health.error_count;
    return;
  }
  if (baseIdOf(f.id) != cfg_.base_id) return;
  const std::uint8_t op = opcodeOf(f.id);
  switch (state_) {
    case State::kSetCalibration:
      if (op == kSetActiveCalibration && f.len >= 1 && f.data[0] == cfg_.calibration_index) step_done_ = true;
      break;
    case State::kReadCounts:
      if (op == kCountsPerUnit && f.len == 8) {
        cal_.counts_per_force = readU32(&f.data[0]);
        cal_.counts_per_torque = readU32(&f.data[4]);
        step_done_ = cal_.counts_per_force >= 1 && cal_.counts_per_force <= 1000000000U && cal_.counts_per_torque >= 1 &&
                     cal_.counts_per_torque <= 1000000000U;
        if (!step_done_) problem_ = "implausible counts per unit";
      }
      break;
    case State::kReadUnits:
      if (op == kUnitCodes && f.len >= 2) {
        cal_.force_unit = f.data[0];
        cal_.torque_unit = f.data[1];
        step_done_ = forceUnitToNewton(cal_.force_unit) > 0 && torqueUnitToNewtonMetre(cal_.torque_unit) > 0;
      }
      break;
    case State::kReadMatrix:
      if (op >= kReadCalibrationRow && op <= kReadCalibrationRow + 2 && f.len == 8 &&
          op - kReadCalibrationRow == row_part_) {
        const auto r = static_cast<std::size_t>(row_);
        const auto c = static_cast<std::size_t>(2 * row_part_);
        cal_.matrix[r][c] = readF32(&f.data[0]);
        cal_.matrix[r][c + 1] = readF32(&f.data[4]);
        if (++row_part_ == 3) step_done_ = true;
      }
      break;
    case State::kRun: {
      GaugeSample g;
      if (assembler_.feed(f, g)) {
        latest_.gauges = g.sg;
        latest_.status_word = g.status;
        latest_.saturated = g.saturated;
        std::array<double, 6> ft{};
        gaugesToWrench(cal_, g.sg, bias_, ft);
        for (std::size_t i = 0; i < 3; ++i) {
          latest_.force_S[i] = ft[i];
          latest_.torque_S[i] = ft[i + 3];
        }
        latest_.health.stamp_ns = f.stamp_ns != 0 ? f.stamp_ns : clock_.now();
        ++latest_.health.sequence;
        latest_.health.status = (g.status & kStatusAnyError) != 0 ? hal::DeviceStatus::kDeviceError
                                : g.saturated                      ? hal::DeviceStatus::kInvalid
                                                                   : hal::DeviceStatus::kOk;
        fresh_ = true;
        awaiting_sample_ = false;
        missed_ = 0;
      }
      break;
    }
    case State::kReset:
      break;
  }
}

void AtiNetCanDriver::poll() {
  hal::CanFrame f;
  // Bounded: a flooded bus cannot take the tick (the rest waits for the next).
  for (int k = 0; k < 64 && bus_.receive(f, 0) == hal::CanIoResult::kOk; ++k) handle(f);
}

bool AtiNetCanDriver::requestSample() {
  poll();
  // Configuration steps advance once per tick.
  switch (state_) {
    case State::kReset:
      startStep(State::kSetCalibration);
      return false;
    case State::kSetCalibration:
    case State::kReadCounts:
    case State::kReadUnits:
    case State::kReadMatrix:
      if (step_done_) {
        if (state_ == State::kSetCalibration) {
          startStep(State::kReadCounts);
        } else if (state_ == State::kReadCounts) {
          startStep(State::kReadUnits);
        } else if (state_ == State::kReadUnits) {
          row_ = 0;
          startStep(State::kReadMatrix);
        } else if (++row_ < 6) {
          startStep(State::kReadMatrix);
        } else if (!calibrationPlausible()) {
          reinit();  // never a sample from a calibration that cannot be right
        } else {
          problem_ = "";
          startStep(State::kRun);
        }
      } else if (++wait_ticks_ > cfg_.answer_timeout_ticks) {
        reinit();
      }
      if (state_ != State::kRun) return false;
      [[fallthrough]];
    case State::kRun:
      if (awaiting_sample_ && ++missed_ > cfg_.max_missed_samples) {
        reinit();
        return false;
      }
      awaiting_sample_ = true;
      return bus_.send(request(cfg_.base_id, kReadGauges)) == hal::CanIoResult::kOk;
  }
  return false;
}

bool AtiNetCanDriver::read(hal::WrenchSample& sample) {
  poll();
  sample = latest_;
  if (!fresh_ && sample.health.status == hal::DeviceStatus::kOk) sample.health.status = hal::DeviceStatus::kNoData;
  const bool ok = fresh_ && latest_.health.ok();
  fresh_ = false;
  return ok;
}

}  // namespace dentibot::drivers
