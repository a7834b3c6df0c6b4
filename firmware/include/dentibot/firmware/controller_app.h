// The controller's tasks, run by the cyclic executive (executive.h) against
// devices seen only through their HAL interfaces:
//   sample    joint encoders (ArmPort), string lengths (StringPots), the
//             latest wrench (WrenchSensor) and the request for the next one
//   estimate  PTM forward kinematics (warm start), tooth pose in {F}, arm
//             kinematics from the encoders, gravity compensation and the
//             wrench moved to {F}
//   supervise data age, solver status, timing faults -> verdict; a FREEZE
//             latches until reset
//   decide    (outer loop) flexibility compensator + admittance
//   control   inner loop, twist -> joint velocities (damped inverse),
//             sanitising chain
//   actuate   joint velocity command, or stop on FREEZE
//   publish   one fixed-size record into the telemetry ring
// No heap, no exceptions: every member is fixed-size.
#pragma once

#include <cstdint>

#include "dentibot/control/gravity_compensation.h"
#include "dentibot/control/hybrid_controller.h"
#include "dentibot/control/joint_command_sanitizer.h"
#include "dentibot/control/ptm.h"
#include "dentibot/control/system_geometry.h"
#include "dentibot/control/twist_mapping.h"
#include "dentibot/firmware/executive.h"
#include "dentibot/hal/arm_port.h"
#include "dentibot/hal/string_pots.h"
#include "dentibot/hal/telemetry_sink.h"
#include "dentibot/hal/wrench_sensor.h"

namespace dentibot::firmware {

enum class Verdict : std::uint8_t { kOk = 0, kFreeze };

enum class FreezeReason : std::uint8_t {
  kNone = 0,
  kStalePtm,        // no fresh string lengths for more than max_data_age
  kStaleArm,
  kArmError,        // the arm reports an error, or its connection failed
  kStaleWrench,
  kWrenchDevice,    // board status word error or saturated gauge
  kPtmSolver,       // forward kinematics not converged
  kPtmDevice,       // pot/ADC reading invalid (open, shorted, end stop)
  kNonFiniteCommand,
  kTimingFault,     // task or tick overrun, slip
};
const char* toString(FreezeReason reason);

struct ControllerDevices {
  hal::ArmPort& arm;
  hal::StringPots& pots;
  hal::WrenchSensor& wrench;
  hal::TelemetrySink& telemetry;
};

struct ControllerConfig {
  control::ControlParameters params = control::ControlParameters::published();
  control::ControlScheme scheme = control::ControlScheme::kHybrid;
  control::ArmModel arm = control::meca500R3Nominal();  // the controller's model
  control::SystemGeometry geometry = control::nominalSystemGeometry();
  control::DampedInverseConfig dls;
  control::SanitizerConfig sanitizer;
  control::PtmSolverConfig ptm;
  control::GravityParams gravity;  // identified at start-up (SPEC 4.2)
  std::int64_t max_data_age_ns = 20'000'000;  // 2 ticks at 100 Hz
};

// One published record per tick.
struct ControllerRecord {
  std::uint64_t tick = 0;
  std::int64_t t_ns = 0;
  control::Vec6 p_meas = control::Vec6::Zero();   // T_F_P estimate: t [m], rotation vector [rad]
  control::Vec6 error = control::Vec6::Zero();    // inner-loop error e (with p_adm)
  control::Vec6 twist_F = control::Vec6::Zero();
  control::JointVector qdot = control::JointVector::Zero();
  control::Vec6 p_adm = control::Vec6::Zero();
  control::Vec6 wrench_F = control::Vec6::Zero();  // compensated contact wrench on the file [N, N*m]
  std::uint8_t ptm_status = 0;
  std::uint8_t ptm_iterations = 0;
  Verdict verdict = Verdict::kOk;
  FreezeReason reason = FreezeReason::kNone;
  bool rate_limited = false;
  double condition = 0.0;
};

class ControllerApp {
 public:
  ControllerApp(const ControllerDevices& devices, const ControllerConfig& config);

  // Executive interface.
  void runTask(TaskId task, std::uint64_t tick, std::int64_t now_ns);
  void onTimingFaults(const TimingFaults& faults);
  bool keepRunning() const { return true; }

  const ControllerRecord& lastRecord() const { return record_; }
  Verdict verdict() const { return verdict_; }
  FreezeReason freezeReason() const { return reason_; }
  std::uint32_t ptmFailures() const { return ptm_failures_; }

 private:
  void sample(std::int64_t now_ns);
  void estimate();
  void supervise(std::int64_t now_ns);
  void decide();
  void control();
  void actuate();
  void publish(std::uint64_t tick, std::int64_t now_ns);
  void freeze(FreezeReason r);
  bool usesPtm() const { return cfg_.scheme == control::ControlScheme::kHybrid; }

  ControllerDevices dev_;
  ControllerConfig cfg_;
  control::ArmKinematics kin_;
  control::PtmSolver ptm_;
  control::HybridState hybrid_;

  hal::JointSample joints_;
  hal::StringLengthSample strings_;
  bool strings_valid_ = false;
  std::int64_t last_string_ns_ = 0;
  std::int64_t last_joint_ns_ = 0;
  bool have_joints_ = false;
  bool have_strings_ = false;

  hal::WrenchSample wrench_sample_;
  bool have_wrench_ = false;
  bool wrench_valid_ = true;
  std::int64_t last_wrench_ns_ = 0;
  control::Wrench wrench_F_;

  control::PoseVector ptm_pose_;
  control::PtmSolution ptm_solution_;
  bool have_estimate_ = false;
  control::Transform T_F_P_meas_;
  control::Transform T_F_P_desired_;
  bool have_desired_ = false;
  control::ArmKinematicsState arm_state_;

  control::JointVector qdot_cmd_ = control::JointVector::Zero();
  control::JointVector qdot_prev_ = control::JointVector::Zero();
  bool command_ready_ = false;

  Verdict verdict_ = Verdict::kOk;
  FreezeReason reason_ = FreezeReason::kNone;
  std::uint32_t ptm_failures_ = 0;
  ControllerRecord record_;
};

}  // namespace dentibot::firmware
