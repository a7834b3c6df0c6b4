#include "dentibot/firmware/blackbox/recorder.h"

namespace dentibot::firmware::blackbox {

BlackBoxTap::BlackBoxTap(const ControllerDevices& devices, hal::TelemetrySink* recorder)
    : real_(devices),
      recorder_(recorder),
      arm_(devices.arm, rec_),
      pots_(devices.pots, rec_),
      wrench_(devices.wrench, rec_),
      handpiece_(devices.handpiece, rec_),
      operator_(devices.operator_input, rec_),
      telemetry_(devices.telemetry, rec_),
      recorder_health_(recorder, rec_) {}

ControllerDevices BlackBoxTap::devices() {
  ControllerDevices d{arm_, pots_, wrench_, telemetry_};
  d.handpiece = real_.handpiece != nullptr ? &handpiece_ : nullptr;
  d.operator_input = real_.operator_input != nullptr ? &operator_ : nullptr;
  d.black_box = recorder_ != nullptr ? &recorder_health_ : nullptr;
  return d;
}

void BlackBoxTap::beginTick(std::uint64_t tick) {
  rec_ = TickRecord{};
  rec_.tick = tick;
}

void BlackBoxTap::endTick(const TimingFaults& faults) {
  rec_.timing = faults;
  if (recorder_ != nullptr) (void)recorder_->push(&rec_, sizeof rec_);  // a full ring drops and counts
}

bool BlackBoxTap::Arm::readJoints(hal::JointSample& s) {
  const bool ok = real_.readJoints(s);
  rec_.joints_called = true;
  rec_.joints_returned = ok;
  rec_.joints = s;
  return ok;
}

bool BlackBoxTap::Arm::commandJointVelocity(const std::array<double, 6>& qdot) {
  const bool ok = real_.commandJointVelocity(qdot);
  rec_.arm_call = ArmCall::kVelocity;
  rec_.arm_qdot_rad_s = qdot;
  rec_.arm_call_returned = ok;
  return ok;
}

bool BlackBoxTap::Arm::stop() {
  const bool ok = real_.stop();
  rec_.arm_call = ArmCall::kStop;
  rec_.arm_qdot_rad_s = {};
  rec_.arm_call_returned = ok;
  return ok;
}

bool BlackBoxTap::Pots::read(hal::StringLengthSample& s) {
  const bool ok = real_.read(s);
  rec_.pots_called = true;
  rec_.pots_returned = ok;
  rec_.strings = s;
  return ok;
}

bool BlackBoxTap::Wrench::read(hal::WrenchSample& s) {
  const bool ok = real_.read(s);
  rec_.wrench_called = true;
  rec_.wrench_returned = ok;
  rec_.wrench = s;
  return ok;
}

bool BlackBoxTap::Wrench::requestSample() {
  const bool ok = real_.requestSample();
  rec_.wrench_request_called = true;
  rec_.wrench_request_returned = ok;
  return ok;
}

bool BlackBoxTap::Handpiece::command(const hal::HandpieceCommand& cmd) {
  const bool ok = real_->command(cmd);
  rec_.handpiece_command_called = true;
  rec_.handpiece_command_returned = ok;
  rec_.handpiece_command = cmd;
  return ok;
}

bool BlackBoxTap::Handpiece::read(hal::HandpieceState& s) {
  const bool ok = real_->read(s);
  rec_.handpiece_read_called = true;
  rec_.handpiece_read_returned = ok;
  rec_.handpiece = s;
  return ok;
}

bool BlackBoxTap::Operator::poll(hal::OperatorInputSample& s) {
  const bool ok = real_->poll(s);
  rec_.operator_called = true;
  rec_.operator_returned = ok;
  rec_.operator_input = s;
  return ok;
}

bool BlackBoxTap::Telemetry::push(const void* record, std::size_t size) {
  if (size == sizeof(ControllerRecord)) {
    const auto& r = *static_cast<const ControllerRecord*>(record);
    rec_.published = true;
    rec_.verdict = static_cast<std::uint8_t>(r.verdict);
    rec_.reason = static_cast<std::uint8_t>(r.reason);
    rec_.state = static_cast<std::uint8_t>(r.state);
    rec_.transition = static_cast<std::uint8_t>(r.transition);
    rec_.record_digest = digest(r);
    for (int i = 0; i < 6; ++i) rec_.wrench_F[static_cast<std::size_t>(i)] = r.wrench_F[i];
    rec_.depth_m = r.depth;
    rec_.desired_force_N = r.desired_force;
    rec_.spin_rpm = r.spin_rpm;
  }
  return real_.push(record, size);
}

std::uint64_t BlackBoxTap::Recorder::dropped() const {
  const std::uint64_t n = real_ != nullptr ? real_->dropped() : 0;
  rec_.recorder_dropped_read = true;
  rec_.recorder_dropped = n;
  return n;
}

}  // namespace dentibot::firmware::blackbox
