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
#include "dentibot/fsm/safety_supervisor.h"
#include "dentibot/control/patient_pose_filter.h"
#include "dentibot/control/patient_speed_estimator.h"
#include "dentibot/hal/arm_port.h"
#include "dentibot/hal/handpiece_motor.h"
#include "dentibot/hal/operator_input.h"
#include "dentibot/control/canal_path.h"
#include "dentibot/fsm/procedure_state_machine.h"
#include "dentibot/hal/string_pots.h"
#include "dentibot/hal/telemetry_sink.h"
#include "dentibot/hal/wrench_sensor.h"

namespace dentibot::firmware {

// The supervisor's verdict and reason (fsm/safety_supervisor.h); FREEZE latches.
using Verdict = fsm::SafetyVerdict;
using FreezeReason = fsm::SafetyReason;
using fsm::toString;

struct ControllerDevices {
  hal::ArmPort& arm;
  hal::StringPots& pots;
  hal::WrenchSensor& wrench;
  hal::TelemetrySink& telemetry;
  hal::HandpieceMotor* handpiece = nullptr;     // the procedure turns the file through it
  hal::OperatorInput* operator_input = nullptr;  // the dentist's start, apex, stop, ...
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
  fsm::SupervisorConfig supervisor;  // S2 limits and margins, S3 speeds, data age (2 ticks)
  double patient_speed_window = 1.0;  // s, of the patient speed estimate
  // The tooth's pose in the world is filtered before the relative pose is
  // recomposed with the arm's (control/patient_pose_filter.h); theta 0: the
  // raw PTM pose, as published.
  control::PatientPoseFilterConfig pose_filter;
  // The procedure of SPEC 8: the state machine decides the mode (HRC:
  // admittance only; automatic: the hybrid controller with the desired
  // force along z), the file's rotation, and when p_d is recorded. Off: the
  // fixed `scheme` runs from the first estimate on (the SPEC 11 experiments).
  bool run_procedure = false;
  fsm::ProcedureConfig procedure;
  const control::CanalModel* canal = nullptr;  // preoperative model: depth along its path
  double apex_warning_distance = 1e-3;  // m: warn when the tip is this close to the canal length
  // The working length, canal length minus this: the insertion ends there
  // and the force loop does not advance the file beyond it (against
  // over-instrumentation). 0: the canal length itself, so that the PTM's
  // depth error (tenths of a millimetre) cannot hold the file short of where
  // the dentist signals the apex.
  double working_length_margin = 0.0;  // m
  // Procedure: the lateral (x, y) admittance gain is lowered with the
  // insertion depth so that its loop gain against the file's bending
  // stiffness at the entrance stays at most this (control/file_flexibility.h;
  // <= 0: the published gain at every depth).
  double max_lateral_loop_gain = 1.0;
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
  fsm::ProcedureState state = fsm::ProcedureState::kIdle;
  fsm::Transition transition = fsm::Transition::kNone;  // taken this tick
  double depth = 0.0;          // m, measured insertion depth
  double desired_force = 0.0;  // N
  double spin_rpm = 0.0;
  bool apex_warning = false;   // the tip within apex_warning_distance of the canal length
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
  // This tick's check (the verdict above latches FREEZE; this does not).
  const fsm::SupervisorVerdict& lastCheck() const { return last_check_; }
  const fsm::ProcedureState& procedureState() const { return proc_state_; }
  const fsm::ProcedureTimers& procedureTimers() const { return proc_timers_; }
  double patientSpeed() const { return patient_speed_.linearSpeed(cfg_.params.inner_period); }
  double patientAngularSpeed() const { return patient_speed_.angularSpeed(cfg_.params.inner_period); }

 private:
  void sample(std::int64_t now_ns);
  void estimate();
  void supervise(std::int64_t now_ns);
  void decide();
  double workingLength() const {  // m, 0 without a canal model
    return cfg_.canal != nullptr ? cfg_.canal->length_mm * 1e-3 - cfg_.working_length_margin : 0.0;
  }
  void control();
  void actuate();
  void publish(std::uint64_t tick, std::int64_t now_ns);
  void freeze(FreezeReason r);
  // The PTM steers scheme (c) and the procedure; (a) and (b) run without it.
  bool usesPtm() const { return cfg_.run_procedure || cfg_.scheme == control::ControlScheme::kHybrid; }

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
  bool last_command_finite_ = true;
  double last_command_speed_ratio_ = 0.0;
  bool timing_fault_ = false;
  double stroke_margin_ = 1.0;
  control::StringLengths last_lengths_ = control::StringLengths::Zero();
  bool have_last_lengths_ = false;
  double string_step_ = 0.0;
  control::PatientPoseFilter pose_filter_;
  control::PatientSpeedEstimator patient_speed_;
  fsm::SupervisorVerdict last_check_;

  // The procedure.
  fsm::ProcedureState proc_state_ = fsm::ProcedureState::kIdle;
  fsm::ProcedureTimers proc_timers_;
  fsm::ProcedureOutputs proc_out_;
  fsm::OperatorCommand pending_command_ = fsm::OperatorCommand::kNone;
  fsm::Transition transition_ = fsm::Transition::kNone;
  control::ControlScheme scheme_now_ = control::ControlScheme::kHybrid;
  double depth_ = 0.0;
  void stepProcedure();
  Verdict verdict_ = Verdict::kOk;
  FreezeReason reason_ = FreezeReason::kNone;
  std::uint32_t ptm_failures_ = 0;
  ControllerRecord record_;
};

}  // namespace dentibot::firmware
