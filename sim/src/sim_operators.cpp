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

SimDentist::SimDentist(Plant& plant, const hal::Clock& clock, const fsm::ProcedureState& state,
                       const DentistScript& script)
    : plant_(plant), clock_(clock), state_(state), script_(script), next_start_(script.start_at) {
  if (script_.file_count > 0 && script_.files[0] != nullptr) plant_.changeFile(*script_.files[0]);
}

bool SimDentist::poll(hal::OperatorInputSample& sample) {
  sample = hal::OperatorInputSample{};
  sample.health.status = hal::DeviceStatus::kOk;
  sample.health.stamp_ns = clock_.now();
  const double t = plant_.time();
  const bool idle = state_ == fsm::ProcedureState::kIdle;
  const double dt = last_poll_ >= 0.0 ? t - last_poll_ : 0.0;
  last_poll_ = t;
  if (ended_) return false;
  if (!idle) left_idle_ = true;
  if (!started_ && t >= next_start_ && idle) {
    started_ = true;
    left_idle_ = false;
    apex_signalled_ = false;
    idle_since_ = -1.0;
    if (!flush_pending_) {  // a new round (not the same file after irrigation)
      resumes_ = 0;
      shaping_time_ = 0.0;
    }
    flush_pending_ = false;
    sample.event = hal::OperatorEvent::kStart;
    return true;
  }
  // Troubleshooting: resume after the reaction time, a bounded number of times.
  if (started_ && state_ == fsm::ProcedureState::kHrcWait) {
    if (hrc_since_ < 0.0) hrc_since_ = t;
    if (t - hrc_since_ < script_.hrc_reaction) return false;
    hrc_since_ = t;  // pressed: the next press after another reaction time
    if (resumes_ < script_.max_resumes) {
      ++resumes_;
      ++resumes_total_;
      sample.event = hal::OperatorEvent::kResume;
      return true;
    }
    ended_ = true;
    ended_at_ = t;
    sample.event = hal::OperatorEvent::kEndTreatment;
    return true;
  }
  hrc_since_ = -1.0;
  if (state_ == fsm::ProcedureState::kCleaningShaping) {
    shaping_time_ += dt;
    if (script_.flush_every > 0.0 && shaping_time_ >= script_.flush_every && !apex_signalled_) {
      shaping_time_ = 0.0;
      flush_pending_ = true;
      ++flushes_;
      sample.event = hal::OperatorEvent::kFlushNeeded;
      return true;
    }
  }
  // "Apex reached" pressed and the controller still shaping (the press came
  // in the tick it reversed, which takes precedence): pressed again after
  // the reaction time, as a dentist watching the GUI does.
  if (apex_signalled_ && state_ == fsm::ProcedureState::kCleaningShaping && t - apex_signalled_at_ >= script_.hrc_reaction) {
    apex_signalled_at_ = t;
    sample.event = hal::OperatorEvent::kApexReached;
    return true;
  }
  const CanalModel* canal = plant_.config().canal;
  if (canal != nullptr && started_ && !apex_signalled_ && state_ == fsm::ProcedureState::kCleaningShaping) {
    const control::Transform T_P_F = plant_.trueToothInFile().inverse();
    const double depth = control::insertionDepth(*canal, T_P_F.apply(control::Vec3(0, 0, plant_.config().file.working_length)));
    const FileSize& f = plant_.fileSize();
    const bool auxiliary = f.name[0] == 'S' && f.name[1] == 'X';
    const double working_length = auxiliary ? script_.auxiliary_fraction * canal->length_mm * 1e-3
                                            : canal->length_mm * 1e-3 - script_.apex_margin;
    if (depth >= working_length) {
      apex_signalled_ = true;
      apex_signalled_at_ = t;
      ++apex_signals_;
      sample.event = hal::OperatorEvent::kApexReached;
      return true;
    }
  }
  if (started_ && left_idle_ && idle) {
    // The round is over: the next file, or the end of the treatment.
    if (idle_since_ < 0) idle_since_ = t;
    if (flush_pending_) {  // irrigation, then the same file again
      started_ = false;
      next_start_ = t + script_.flush_time;
      return false;
    }
    if (t - idle_since_ < script_.end_after_idle) return false;
    ++round_;
    started_ = false;
    if (round_ < script_.file_count && script_.files[static_cast<std::size_t>(round_)] != nullptr) {
      const FileSize& next = *script_.files[static_cast<std::size_t>(round_)];
      plant_.changeFile(next);
      next_start_ = t + script_.change_time;
      sample.event = hal::OperatorEvent::kFileChange;
      sample.file_size = static_cast<std::uint8_t>(std::lround(next.tip_diameter * 1e5));  // ISO size: tip in 1/100 mm
      return true;
    }
    ended_ = true;
    ended_at_ = t;
    sample.event = hal::OperatorEvent::kEndTreatment;
    return true;
  }
  return false;
}

void SimDentist::guide() {
  using control::Vec3;
  const double t = plant_.time();
  const bool hrc = state_ == fsm::ProcedureState::kHrcWait || (state_ == fsm::ProcedureState::kIdle && t > 0.0);
  if (!script_.hold_in_hrc || !hrc || ended_) {
    holding_ = false;
    plant_.setHandWrench(control::Wrench{});
    return;
  }
  const control::Transform T_P_F = plant_.trueToothInFile().inverse();
  if (!holding_ || held_in_ != state_) {
    hold_T_P_F_ = T_P_F;
    if (state_ == fsm::ProcedureState::kHrcWait) hold_T_P_F_.t -= script_.hrc_relief * T_P_F.R.col(2);
    holding_ = true;
    held_in_ = state_;
    last_guide_t_ = -1.0;
  }
  // The error in {F}: where the hand wants the file, seen from the file.
  const Vec3 e_F = T_P_F.R.transpose() * (hold_T_P_F_.t - T_P_F.t);
  Vec3 rot_F = control::rotationVector(T_P_F.R.transpose() * hold_T_P_F_.R);
  rot_F.z() = 0.0;
  const double dt = last_guide_t_ >= 0.0 ? t - last_guide_t_ : 0.0;
  const Vec3 de_F = dt > 0.0 ? Vec3((e_F - last_error_F_) / dt) : Vec3::Zero();
  last_error_F_ = e_F;
  last_guide_t_ = t;
  Vec3 f = script_.hand_stiffness * e_F + script_.hand_damping * de_F;
  if (f.norm() > script_.hand_max_force) f *= script_.hand_max_force / f.norm();
  Vec3 tau = script_.hand_rot_stiffness * rot_F;
  if (tau.norm() > script_.hand_max_torque) tau *= script_.hand_max_torque / tau.norm();
  plant_.setHandWrench(control::Wrench{f, tau});
}

}  // namespace dentibot::sim
