#include "dentibot/sim/sim_operators.h"

#include <cmath>

namespace dentibot::sim {

bool SimHandpiece::command(const hal::HandpieceCommand& cmd) {
  const double sign = cmd.direction == hal::SpinDirection::kForward ? 1.0
                      : cmd.direction == hal::SpinDirection::kReverse ? -1.0
                                                                      : 0.0;
  plant_.setFileSpeedTarget(sign * std::fabs(cmd.speed_rpm) * 2.0 * control::kPi / 60.0);
  return true;
}

bool SimHandpiece::read(hal::HandpieceState& s) {
  s.statusword = 0x0027;  // ready to switch on, switched on, operation enabled, quick stop off
  s.state = hal::decodeCia402State(s.statusword);
  s.speed_rpm = plant_.fileSpeed() * 60.0 / (2.0 * control::kPi);
  s.health.status = hal::DeviceStatus::kOk;
  s.health.stamp_ns = clock_.now();
  s.health.sequence = ++sequence_;
  return true;
}

bool SimDentist::poll(hal::OperatorInputSample& sample) {
  sample = hal::OperatorInputSample{};
  sample.health.status = hal::DeviceStatus::kOk;
  sample.health.stamp_ns = clock_.now();
  const double t = plant_.time();
  if (state_ != fsm::ProcedureState::kIdle) left_idle_ = true;
  if (!started_ && t >= script_.start_at && state_ == fsm::ProcedureState::kIdle) {
    started_ = true;
    sample.event = hal::OperatorEvent::kStart;
    return true;
  }
  const CanalModel* canal = plant_.config().canal;
  if (canal != nullptr && !apex_signalled_ && state_ == fsm::ProcedureState::kCleaningShaping) {
    const control::Transform T_P_F = plant_.trueToothInFile().inverse();
    const double depth = control::insertionDepth(*canal, T_P_F.apply(control::Vec3(0, 0, plant_.config().file.working_length)));
    if (depth >= canal->length_mm * 1e-3 - script_.apex_margin) {
      apex_signalled_ = true;
      sample.event = hal::OperatorEvent::kApexReached;
      return true;
    }
  }
  if (left_idle_ && !ended_ && state_ == fsm::ProcedureState::kIdle) {
    if (idle_since_ < 0) idle_since_ = t;
    if (t - idle_since_ >= script_.end_after_idle) {
      ended_ = true;
      ended_at_ = t;
      sample.event = hal::OperatorEvent::kEndTreatment;
      return true;
    }
  }
  return false;
}

}  // namespace dentibot::sim
