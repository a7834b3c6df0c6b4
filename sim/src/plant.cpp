#include "dentibot/sim/plant.h"

#include <cmath>

#include "dentibot/control/ptm.h"
#include "dentibot/sim/xorshift.h"

namespace dentibot::sim {

using namespace control;

ArmModel perturbedArmModel(const ArmModel& nominal, std::uint64_t seed, double max_length, double max_angle) {
  Xorshift64Star rng(seed * 0xD1B54A32D192ED03ULL + 0x8CB92BA72F3D8DD7ULL);
  auto u = [&rng]() { return rng.uniformSigned(); };
  ArmModel m = nominal;
  for (auto& r : m.dh) {
    r.a += max_length * u();
    r.d += max_length * u();
    r.alpha += max_angle * u();
    r.theta_offset += max_angle * u();
  }
  return m;
}

Plant::Plant(const PlantConfig& config)
    : config_(config),
      arm_(config.arm, config.q0),
      kin_(config.arm.model),
      circle_(config.circle),
      ramp_(config.ramp),
      random_(config.random),
      adc_(config.adc),
      board_(can_.deviceSide(), config.ati),
      meca_(arm_link_.deviceSide(), arm_, config.meca),
      profile_(config.canal != nullptr ? *config.canal : CanalModel{}),
      shaping_(profile_, config.cutting),
      bending_(config.file) {
  if (config_.file_size != nullptr) {
    changeFile(*config_.file_size);
  } else {
    // The generic file of EndoFile: linear from the tip to the base.
    size_.tip_diameter = config_.file.tip_diameter;
    size_.max_diameter = config_.file.base_diameter;
    size_.taper = (config_.file.base_diameter - config_.file.tip_diameter) / config_.file.working_length;
  }
  size_.working_length = config_.file.working_length;
  bending_ = FileBending(config_.file);
  T_G_A0_ = kin_.forward(config_.q0) * config_.geometry.T_R_B * config_.T_B_A_start;
  sampleSensors();
}

void Plant::changeFile(const FileSize& size) {
  size_ = size;
  size_.working_length = config_.file.working_length;
  config_.file.tip_diameter = size.tip_diameter;
  config_.file.taper = size.taper;
  config_.file.base_diameter = size.max_diameter;
  config_.file.size = &size_;  // the contact model reads the same diameter profile
  bending_ = FileBending(config_.file);
}

Transform Plant::patientDisplacement(double t) const {
  switch (config_.motion) {
    case PatientMotionKind::kStatic: return Transform::identity();
    case PatientMotionKind::kSlantedCircle: return circle_.displacement(t);
    case PatientMotionKind::kLinearRamp: return ramp_.displacement(t);
    case PatientMotionKind::kRandom: return random_.displacement(t);
  }
  return Transform::identity();
}

Transform Plant::anchorInBase(const Transform& T_G_R) const {
  Transform D = patientDisplacement(std::fmax(0.0, time() - motion_start_));
  if (jerk_t0_ >= 0 && time() > jerk_t0_) {
    const double s = std::fmin(time() - jerk_t0_, jerk_duration_);
    D = D * Transform::fromParts(Mat3::Identity(), D.R.transpose() * (jerk_v_A_ * s));
  }
  const Transform T_G_B = T_G_R * config_.geometry.T_R_B;
  return T_G_B.inverse() * (T_G_A0_ * D);
}

Transform Plant::trueAnchorInBase() const { return anchorInBase(kin_.forward(arm_.q())); }

Transform Plant::trueToothInFile() const { return config_.geometry.toothInFile(trueAnchorInBase()); }

Transform Plant::trueFileInGround() const { return kin_.forward(arm_.q()) * config_.geometry.T_R_F; }

Transform Plant::trueToothInGround() const { return trueFileInGround() * trueToothInFile(); }

std::array<double, 6> Plant::trueStringLengths() const { return stringLengths(trueAnchorInBase()); }

std::array<double, 6> Plant::stringLengths(const Transform& T) const {
  const PtmGeometry g = ptmPublishedGeometry();
  std::array<double, 6> l{};
  for (std::size_t i = 0; i < 6; ++i) l[i] = (T.apply(g.a_A[i]) - g.b_B[i]).norm();
  return l;
}

Mat3 Plant::trueR_R_S() const { return config_.geometry.T_R_S.R * rotZ(config_.mount_angle_error); }

Wrench Plant::gravityWrenchAt(const Mat3& R_G_R) const {
  const Vec3 w_G(0.0, 0.0, -config_.handpiece_mass * 9.80665);
  const Vec3 f_S = (R_G_R * trueR_R_S()).transpose() * w_G;
  return Wrench{f_S, config_.handpiece_centroid_S.cross(f_S)};
}

void Plant::sampleSensors() {
  // One forward kinematics of the true arm per step serves every sensor.
  const Transform T_G_R = kin_.forward(arm_.q());
  const Transform T_B_A = anchorInBase(T_G_R);
  adc_.convert(stringLengths(T_B_A), t_ns_);
  Wrench w_S = gravityWrenchAt(T_G_R.R);
  if (config_.canal != nullptr) {
    // The file in the tooth: T_P_F from the true chain, contact wrench at {F}
    // moved to the sensor origin.
    const Transform T_P_F = config_.geometry.toothInFile(T_B_A).inverse();
    // Axial sliding of the file in the canal since the last step.
    const Vec3 tip_P = T_P_F.apply(Vec3(0, 0, config_.file.working_length));
    const double v_axial = steps_ > 0 ? (tip_P.z() - prev_tip_depth_) / config_.dt : 0.0;
    prev_tip_depth_ = tip_P.z();
    contact_ = fileCanalContact(profile_, config_.file, bending_, T_P_F, v_axial, file_speed_);
    SideContact side;  // none unless the chain carries the lateral contact's friction
    if (config_.cutting.chain_carries_side_friction && contact_.normal_sum > 0.0) {
      side.normal = contact_.normal_sum;
      side.radius = contact_.normal_moment / contact_.normal_sum;
      side.friction = config_.file.friction;
    }
    cutting_ = shaping_.step(size_, T_P_F, file_speed_, v_axial, contact_.tip_force, config_.dt, side);
    // The wall's friction on the bent file goes through the same feed chain:
    // it acts at the engaged file's sliding speed, not the handpiece's.
    if (side.normal > 0.0 && !shaping_.fractured() && cutting_.engaged_velocity != v_axial) {
      contact_ = fileCanalContact(profile_, config_.file, bending_, T_P_F, cutting_.engaged_velocity, file_speed_);
    }
    if (fracture_armed_ && !shaping_.fractured() && file_speed_ > 1.0 && std::fabs(cutting_.torque) > fracture_min_torque_) {
      shaping_.fracture();
      fracture_armed_ = false;
      fracture_onset_ = time();
      cutting_ = CuttingOutput{};  // the break: nothing of this step's cut reaches the handpiece
    }
    if (shaping_.fractured()) contact_ = FileContact{};  // the stump no longer reaches the wall
    contact_.wrench_F.f.z() += cutting_.axial_force;
    contact_.wrench_F.tau.z() += cutting_.torque;
    if (obstruction_armed_ && !shaping_.fractured()) {
      if (file_speed_ > 1.0) {
        if (obstruction_onset_ < 0.0) {
          obstruction_onset_ = time();
          obstruction_base_torque_ = std::fabs(contact_.wrench_F.tau.z());
        }
        obstruction_torque_ = std::fmin(obstruction_max_, obstruction_torque_ + obstruction_rate_ * config_.dt);
        contact_.wrench_F.tau.z() -= obstruction_torque_;  // opposes the forward rotation
      } else if (obstruction_onset_ >= 0.0) {
        obstruction_armed_ = false;  // stopped or reversed: the file is free of it
        obstruction_released_ = time();
        obstruction_release_torque_ = obstruction_torque_;
        obstruction_torque_ = 0.0;
      }
    }
    peak_axial_torque_ = std::fmax(peak_axial_torque_, std::fabs(contact_.wrench_F.tau.z()));
    peak_apical_force_ = std::fmax(peak_apical_force_, -contact_.wrench_F.f.z());
  }
  // The file's contact and the dentist's hand, both at {F}, moved to the sensor origin.
  const Vec3 f_F = contact_.wrench_F.f + hand_F_.f;
  const Vec3 tau_F = contact_.wrench_F.tau + hand_F_.tau;
  if (f_F.squaredNorm() > 0.0 || tau_F.squaredNorm() > 0.0) {
    const Transform T_S_F = Transform::fromParts(trueR_R_S(), config_.geometry.T_R_S.t).inverse() * config_.geometry.T_R_F;
    w_S.f += T_S_F.R * f_F;
    w_S.tau += T_S_F.R * tau_F + T_S_F.t.cross(T_S_F.R * f_F);
  }
  board_.setTrueWrench(w_S);
  board_.process();
}

void Plant::advanceTo(hal::TimeNs t_ns) {
  const auto step_ns = static_cast<hal::TimeNs>(std::llround(config_.dt * 1e9));
  while (t_ns_ + step_ns <= t_ns) {
    arm_.step(time(), config_.dt);
    ++steps_;
    t_ns_ = steps_ * step_ns;
    meca_.step(time());
    file_speed_ += (file_speed_target_ - file_speed_) * (1.0 - std::exp(-config_.dt / config_.motor_time_constant));
    sampleSensors();
  }
}

}  // namespace dentibot::sim
