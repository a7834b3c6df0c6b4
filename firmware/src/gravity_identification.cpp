#include "dentibot/firmware/gravity_identification.h"

#include <cmath>

namespace dentibot::firmware {

using namespace control;

namespace {
// Wrist offsets (rad) of the poses around the start: the pattern spreads the
// handpiece's axis over the sphere as far as the wrist allows.
JointVector offsetOf(int j) {
  JointVector d = JointVector::Zero();
  const double x = static_cast<double>(j);
  d[3] = degToRad(40.0) * std::sin(1.3 * x);
  d[4] = degToRad(35.0) * std::cos(0.9 * x);
  d[5] = degToRad(60.0) * std::sin(2.1 * x + 0.4);
  return d;
}
}  // namespace

GravityIdentificationRoutine::GravityIdentificationRoutine(hal::ArmPort& arm, hal::WrenchSensor& wrench,
                                                           const ArmModel& model, const Mat3& R_R_S_nominal,
                                                           const GravityRoutineConfig& config)
    : arm_(arm), wrench_(wrench), kin_(model), R_R_S_nominal_(R_R_S_nominal), cfg_(config) {}

void GravityIdentificationRoutine::fail(const char* why) {
  failure_ = why;
  status_ = GravityRoutineStatus::kFailed;
  (void)arm_.stop();
}

bool GravityIdentificationRoutine::moveTowards(const JointVector& target) {
  const JointVector e = target - q_;
  if (e.cwiseAbs().maxCoeff() < cfg_.tolerance) {
    (void)arm_.commandJointVelocity({});
    return true;
  }
  std::array<double, 6> v{};
  for (int i = 0; i < kArmJoints; ++i) {
    v[static_cast<std::size_t>(i)] = std::fmax(-cfg_.max_joint_speed, std::fmin(cfg_.max_joint_speed, cfg_.gain * e[i]));
  }
  if (!arm_.commandJointVelocity(v)) fail("the arm refused a velocity command");
  return false;
}

GravityRoutineStatus GravityIdentificationRoutine::step() {
  if (status_ != GravityRoutineStatus::kRunning) return status_;
  hal::JointSample js;
  if (!arm_.readJoints(js) || !js.health.ok()) {
    phase_time_ += cfg_.period_s;
    if (phase_time_ > cfg_.pose_timeout_s) fail("no joint positions from the arm");
    return status_;
  }
  for (int i = 0; i < kArmJoints; ++i) q_[i] = js.q_rad[static_cast<std::size_t>(i)];
  hal::WrenchSample ws;
  const bool fresh = wrench_.read(ws) && ws.health.ok() && !ws.saturated && ws.health.sequence != last_sequence_;
  if (fresh) last_sequence_ = ws.health.sequence;
  (void)wrench_.requestSample();
  phase_time_ += cfg_.period_s;
  switch (phase_) {
    case Phase::kStart:
      q0_ = q_;
      phase_ = Phase::kMove;
      phase_time_ = 0;
      break;
    case Phase::kMove:
      if (moveTowards(q0_ + offsetOf(pose_))) {
        phase_ = Phase::kSettle;
        phase_time_ = 0;
      } else if (phase_time_ > cfg_.pose_timeout_s) {
        fail("the arm did not reach an identification pose in time");
      }
      break;
    case Phase::kSettle:
      (void)arm_.commandJointVelocity({});
      if (phase_time_ >= cfg_.settle_s) {
        phase_ = Phase::kAverage;
        phase_time_ = 0;
        sum_.setZero();
        count_ = 0;
      }
      break;
    case Phase::kAverage:
      (void)arm_.commandJointVelocity({});
      if (fresh) {
        sum_ << sum_.head<3>() + Vec3(ws.force_S[0], ws.force_S[1], ws.force_S[2]),
            sum_.tail<3>() + Vec3(ws.torque_S[0], ws.torque_S[1], ws.torque_S[2]);
        ++count_;
      }
      if (phase_time_ >= cfg_.average_s) {
        if (count_ < 5) {
          fail("too few force/torque readings at an identification pose");
          break;
        }
        const Vec6 mean = sum_ / static_cast<double>(count_);
        samples_[static_cast<std::size_t>(pose_)] =
            GravitySample{kin_.forward(q_).R, Wrench{mean.head<3>(), mean.tail<3>()}};
        ++pose_;
        phase_ = pose_ < GravityRoutineConfig::kPoses ? Phase::kMove : Phase::kReturn;
        phase_time_ = 0;
      }
      break;
    case Phase::kReturn:
      if (moveTowards(q0_)) {
        id_ = identifyGravity(samples_, R_R_S_nominal_);
        if (!id_.ok()) {
          fail(toString(id_.status));
          break;
        }
        const double mass = identifiedMassKg();
        if (std::fabs(mass - cfg_.known_mass_kg) > cfg_.mass_tolerance * cfg_.known_mass_kg) {
          fail("the identified weight disagrees with the handpiece's known mass (sensor scaling or calibration index?)");
          break;
        }
        status_ = GravityRoutineStatus::kDone;
      } else if (phase_time_ > cfg_.pose_timeout_s) {
        fail("the arm did not return to its start pose in time");
      }
      break;
  }
  return status_;
}

}  // namespace dentibot::firmware
