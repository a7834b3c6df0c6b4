// The start-up gravity identification (SPEC 4.2) as the controller runs it
// on the arm: through hal::ArmPort and hal::WrenchSensor only, it moves the
// wrist through a fixed set of orientations around the pose it starts from,
// at each lets the arm settle, averages the sensor's readings in free air,
// and identifies the handpiece's weight, centroid, the sensor's bias and
// mounting angle by least squares (control/gravity_compensation.h). Back at
// the start pose it checks the identified weight against the handpiece's
// known mass (a wrongly scaled sensor — a wrong calibration index — fails
// here, not in the canal). Call step() once per executive tick.
// No heap, no exceptions.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/control/gravity_compensation.h"
#include "dentibot/control/meca500_kinematics.h"
#include "dentibot/hal/arm_port.h"
#include "dentibot/hal/wrench_sensor.h"

namespace dentibot::firmware {

struct GravityRoutineConfig {
  static constexpr int kPoses = 8;
  double max_joint_speed = 0.5;      // rad/s, each joint
  double gain = 2.0;                 // 1/s, joint-space P towards each pose
  double tolerance = 0.003;          // rad, pose reached
  double settle_s = 0.4;             // at rest before averaging
  double average_s = 0.4;            // readings averaged per pose
  double pose_timeout_s = 10.0;      // reaching one pose
  double known_mass_kg = 0.40;       // the handpiece as weighed
  double mass_tolerance = 0.2;       // relative: identified weight within +-20 %
  double period_s = 0.01;            // executive tick
};

enum class GravityRoutineStatus : std::uint8_t { kRunning = 0, kDone, kFailed };

class GravityIdentificationRoutine {
 public:
  GravityIdentificationRoutine(hal::ArmPort& arm, hal::WrenchSensor& wrench, const control::ArmModel& model,
                               const control::Mat3& R_R_S_nominal, const GravityRoutineConfig& config);

  GravityRoutineStatus step();
  GravityRoutineStatus status() const { return status_; }
  const control::GravityIdentification& result() const { return id_; }
  const char* failure() const { return failure_; }
  double identifiedMassKg() const { return id_.params.w_G.norm() / 9.80665; }
  int posesDone() const { return pose_; }

 private:
  enum class Phase : std::uint8_t { kStart, kMove, kSettle, kAverage, kReturn };
  void fail(const char* why);
  bool moveTowards(const control::JointVector& target);  // true when there

  hal::ArmPort& arm_;
  hal::WrenchSensor& wrench_;
  control::ArmKinematics kin_;
  control::Mat3 R_R_S_nominal_;
  GravityRoutineConfig cfg_;
  GravityRoutineStatus status_ = GravityRoutineStatus::kRunning;
  Phase phase_ = Phase::kStart;
  int pose_ = 0;
  double phase_time_ = 0.0;
  control::JointVector q_ = control::JointVector::Zero(), q0_ = control::JointVector::Zero();
  std::array<control::GravitySample, GravityRoutineConfig::kPoses> samples_{};
  control::Vec6 sum_ = control::Vec6::Zero();
  int count_ = 0;
  std::uint32_t last_sequence_ = 0;
  control::GravityIdentification id_;
  const char* failure_ = "";
};

}  // namespace dentibot::firmware
