#include "dentibot/firmware/controller_app.h"

#include <cmath>

namespace dentibot::firmware {

// The HAL's operator events map one to one onto the state machine's commands.
static_assert(static_cast<int>(hal::OperatorEvent::kStart) == static_cast<int>(fsm::OperatorCommand::kStart));
static_assert(static_cast<int>(hal::OperatorEvent::kApexReached) == static_cast<int>(fsm::OperatorCommand::kApexReached));
static_assert(static_cast<int>(hal::OperatorEvent::kFlushNeeded) == static_cast<int>(fsm::OperatorCommand::kFlushNeeded));
static_assert(static_cast<int>(hal::OperatorEvent::kStop) == static_cast<int>(fsm::OperatorCommand::kStop));
static_assert(static_cast<int>(hal::OperatorEvent::kResume) == static_cast<int>(fsm::OperatorCommand::kResume));
static_assert(static_cast<int>(hal::OperatorEvent::kFileChange) == static_cast<int>(fsm::OperatorCommand::kFileChange));
static_assert(static_cast<int>(hal::OperatorEvent::kEndTreatment) == static_cast<int>(fsm::OperatorCommand::kEndTreatment));

using namespace control;

ControllerApp::ControllerApp(const ControllerDevices& devices, const ControllerConfig& config)
    : dev_(devices),
      cfg_(config),
      kin_(config.arm),
      ptm_(ptmPublishedGeometry(), PtmSolver::strokeAt(ptmPublishedGeometry(), ptmNominalPose(), 0.019), config.ptm),
      ptm_pose_(poseFromTransform(ptmNominalPose())),
      pose_filter_(config.pose_filter),
      patient_speed_(static_cast<int>(std::lround(config.patient_speed_window / config.params.inner_period))),
      scheme_now_(config.run_procedure ? ControlScheme::kAdmittanceOnly : config.scheme) {}

void ControllerApp::freeze(FreezeReason r) {
  if (verdict_ == Verdict::kFreeze) return;  // latched; the first cause is kept
  verdict_ = Verdict::kFreeze;
  reason_ = r;
}

void ControllerApp::runTask(TaskId task, std::uint64_t tick, std::int64_t now_ns) {
  switch (task) {
    case TaskId::kSample: sample(now_ns); break;
    case TaskId::kEstimate: estimate(); break;
    case TaskId::kSupervise: supervise(now_ns); break;
    case TaskId::kProcedure:
      if (cfg_.run_procedure) stepProcedure();
      break;
    case TaskId::kDecide: decide(); break;
    case TaskId::kControl: control(); break;
    case TaskId::kActuate: actuate(); break;
    case TaskId::kPublish: publish(tick, now_ns); break;
  }
}

void ControllerApp::onTimingFaults(const TimingFaults& faults) {
  if (faults.any()) timing_fault_ = true;
}

void ControllerApp::sample(std::int64_t now_ns) {
  (void)now_ns;
  if (dev_.arm.readJoints(joints_) && joints_.health.ok()) {
    last_joint_ns_ = joints_.health.stamp_ns;
    have_joints_ = true;
  }
  const bool fresh = dev_.pots.read(strings_);
  strings_valid_ = strings_.health.status != hal::DeviceStatus::kInvalid;
  if (fresh) {
    last_string_ns_ = strings_.health.stamp_ns;
    have_strings_ = true;
  }
  if (dev_.wrench.read(wrench_sample_)) {
    last_wrench_ns_ = wrench_sample_.health.stamp_ns;
    have_wrench_ = true;
  }
  wrench_valid_ = wrench_sample_.health.status != hal::DeviceStatus::kDeviceError &&
                  wrench_sample_.health.status != hal::DeviceStatus::kInvalid;
  dev_.wrench.requestSample();
  // The dentist's input: kept until the procedure step takes it.
  hal::OperatorInputSample op;
  if (dev_.operator_input != nullptr && dev_.operator_input->poll(op) && op.event != hal::OperatorEvent::kNone) {
    pending_command_ = static_cast<fsm::OperatorCommand>(op.event);
  }
}

void ControllerApp::estimate() {
  JointVector q;
  for (int i = 0; i < kArmJoints; ++i) q[i] = joints_.q_rad[static_cast<std::size_t>(i)];
  arm_state_ = kin_.forwardWithJacobian(q);
  if (have_wrench_ && wrench_valid_) {
    const Wrench raw{Vec3(wrench_sample_.force_S[0], wrench_sample_.force_S[1], wrench_sample_.force_S[2]),
                     Vec3(wrench_sample_.torque_S[0], wrench_sample_.torque_S[1], wrench_sample_.torque_S[2])};
    const Wrench w_S = compensateGravity(cfg_.gravity, raw, arm_state_.T_G_R.R);
    // The identified mounting angle turns {S} about its z axis.
    const Transform T_F_S = cfg_.geometry.T_R_F.inverse() * Transform::fromParts(cfg_.gravity.R_R_S(), cfg_.geometry.T_R_S.t);
    wrench_F_ = wrenchToFrame(w_S, T_F_S);
  }
  if (!have_strings_ || !strings_valid_) return;
  StringLengths l;
  for (int i = 0; i < kPtmStrings; ++i) l[i] = strings_.length_m[static_cast<std::size_t>(i)];
  // How far any string moved since the last sample (plausibility).
  string_step_ = have_last_lengths_ ? (l - last_lengths_).cwiseAbs().maxCoeff() : 0.0;
  last_lengths_ = l;
  have_last_lengths_ = true;
  stroke_margin_ = 1.0;
  for (int i = 0; i < kPtmStrings; ++i) {
    stroke_margin_ = std::fmin(stroke_margin_, ptm_.stroke().half_stroke - std::fabs(l[i] - ptm_.stroke().nominal_length[i]));
  }
  ptm_solution_ = ptm_.forwardKinematics(l, ptm_pose_);
  if (ptm_solution_.ok()) {
    ptm_pose_ = ptm_solution_.pose;
    const Transform T_F_P_ptm = cfg_.geometry.toothInFile(transformFromPose(ptm_pose_));
    if (have_joints_) {
      // The tooth in the world, filtered, then seen again from the file at
      // the arm's current pose (the arm's own motion stays unfiltered).
      const Transform T_G_F = arm_state_.T_G_R * cfg_.geometry.T_R_F;
      const Transform& T_G_P = pose_filter_.update(T_G_F * T_F_P_ptm, cfg_.params.inner_period);
      T_F_P_meas_ = T_G_F.inverse() * T_G_P;
      patient_speed_.push(T_G_P);
    } else {
      T_F_P_meas_ = T_F_P_ptm;
    }
    have_estimate_ = true;
    if (!have_desired_ && !cfg_.run_procedure) {  // experiments: p_d from the first estimate
      T_F_P_desired_ = T_F_P_meas_;
      have_desired_ = true;
    }
    // The live insertion depth: the tip along the canal's path.
    const Vec3 tip_P = T_F_P_meas_.inverse().apply(Vec3(0, 0, cfg_.geometry.file_working_length));
    depth_ = cfg_.canal != nullptr ? insertionDepth(*cfg_.canal, tip_P) : tip_P.z();
  } else {
    ++ptm_failures_;
  }
}

void ControllerApp::supervise(std::int64_t now_ns) {
  fsm::SupervisorInputs in;
  in.arm = {true, have_joints_,
            joints_.health.status != hal::DeviceStatus::kDeviceError &&
                joints_.health.status != hal::DeviceStatus::kTransportError,
            now_ns - last_joint_ns_};
  in.wrench = {true, have_wrench_, wrench_valid_, now_ns - last_wrench_ns_};
  // Schemes (a) and (b) run without the PTM (SPEC 7): its readings neither
  // steer nor stop them.
  in.ptm = {usesPtm(), have_strings_ || !strings_valid_, strings_valid_, now_ns - last_string_ns_};
  in.ptm_solution_ok = !(have_strings_ && strings_valid_) || ptm_solution_.ok();
  in.string_step = string_step_;
  in.measurements_finite = wrench_F_.vector().allFinite() && T_F_P_meas_.t.allFinite() && T_F_P_meas_.R.allFinite();
  in.command_finite = last_command_finite_;
  in.command_speed_ratio = last_command_speed_ratio_;
  in.timing_fault = timing_fault_;
  in.apical_force = -wrench_F_.f.z();  // the tissue pushes the file back along -z of {F}
  in.axial_torque = std::fabs(wrench_F_.tau.z());
  in.patient_speed_valid = usesPtm() && patient_speed_.valid();
  in.patient_speed = patient_speed_.linearSpeed(cfg_.params.inner_period);
  in.patient_angular_speed = patient_speed_.angularSpeed(cfg_.params.inner_period);
  in.stroke_margin = stroke_margin_;
  const fsm::SupervisorVerdict v = fsm::supervise(cfg_.supervisor, in);
  last_check_ = v;
  if (v.verdict == Verdict::kFreeze) freeze(v.reason);
  if (verdict_ != Verdict::kFreeze) {
    verdict_ = v.verdict;
    reason_ = v.reason;
  }
}

void ControllerApp::stepProcedure() {
  fsm::ProcedureInputs in;
  in.command = pending_command_;
  pending_command_ = fsm::OperatorCommand::kNone;
  in.verdict = verdict_;
  in.ptm_ready = have_estimate_ && ptm_solution_.ok();
  in.strings_near_limit = stroke_margin_ < cfg_.supervisor.stroke_margin;
  in.axial_force = -wrench_F_.f.z();
  in.axial_torque = std::fabs(wrench_F_.tau.z());
  in.depth = depth_;
  in.working_length = workingLength();
  const fsm::ProcedureStep st = fsm::step(cfg_.procedure, proc_state_, in, proc_timers_);
  proc_timers_ = fsm::advanceTimers(cfg_.procedure, proc_state_, st, in, cfg_.params.inner_period, proc_timers_);
  if (st.record_desired_pose) {  // p_d on leaving Idle (and on resuming); the admittance starts afresh
    T_F_P_desired_ = T_F_P_meas_;
    have_desired_ = true;
    resetHybridState(hybrid_);
  }
  if (st.transition != fsm::Transition::kNone) transition_ = st.transition;
  proc_state_ = st.next;
  proc_out_ = fsm::procedureOutputs(cfg_.procedure, proc_state_, proc_timers_);
  scheme_now_ = proc_out_.mode == fsm::ControlMode::kAutomatic ? ControlScheme::kHybrid : ControlScheme::kAdmittanceOnly;
  if (dev_.handpiece != nullptr) {
    hal::HandpieceCommand hc;
    hc.speed_rpm = std::fabs(proc_out_.spin_rpm);
    hc.direction = proc_out_.spin_rpm > 0 ? hal::SpinDirection::kForward
                   : proc_out_.spin_rpm < 0 ? hal::SpinDirection::kReverse
                                            : hal::SpinDirection::kStopped;
    if (verdict_ != Verdict::kOk) hc = {};  // both overrides stop the file
    dev_.handpiece->command(hc);
  }
}

void ControllerApp::decide() {
  Vec6 xi_d = Vec6::Zero();
  if (cfg_.run_procedure) xi_d[2] = proc_out_.desired_force;  // the procedure step ran this tick
  // The bounded feed in the automated states; in HRC with the tip in the
  // canal (the file not turning, held by the wall) both ways.
  const bool automatic = cfg_.run_procedure && proc_out_.mode == fsm::ControlMode::kAutomatic;
  const bool hrc_in_canal = cfg_.run_procedure && !automatic && have_estimate_ && depth_ > 0.0;
  const double feed_limit = automatic || hrc_in_canal ? cfg_.procedure.max_feed_speed : 0.0;
  OuterLoopInputs oin{have_wrench_ ? wrench_F_ : Wrench{}, xi_d, feed_limit};
  oin.retract_speed_limit = hrc_in_canal ? cfg_.procedure.max_retract_speed : 0.0;
  oin.feed_stop = cfg_.run_procedure && have_estimate_ && workingLength() > 0.0 && depth_ >= workingLength();
  if (cfg_.run_procedure && cfg_.max_lateral_loop_gain > 0.0 && have_estimate_ && depth_ > 0.0) {
    ControlParameters p = cfg_.params;  // the lateral gains scheduled on the depth
    for (int i = 0; i < 2; ++i) {
      AdmittanceAxisParams& a = p.admittance[static_cast<std::size_t>(i)];
      a.k_a = depthScheduledAdmittanceGain(p.flexibility, a.k_a, a.b_a, p.outer_period, depth_, cfg_.max_lateral_loop_gain);
    }
    outerLoopStep(p, scheme_now_, oin, hybrid_);
  } else {
    outerLoopStep(cfg_.params, scheme_now_, oin, hybrid_);
  }
}

void ControllerApp::control() {
  command_ready_ = false;
  // Motion starts once every sensor has delivered.
  if ((usesPtm() && !have_estimate_) || !have_joints_ || !have_wrench_ || verdict_ == Verdict::kFreeze) return;
  if (cfg_.run_procedure && proc_state_ == fsm::ProcedureState::kFrozen) return;
  // HRC (the supervisor's verdict or the procedure's mode): admittance only, the dentist guides the arm.
  const ControlScheme scheme = verdict_ == Verdict::kHrc ? ControlScheme::kAdmittanceOnly : scheme_now_;
  const Twist twist_F = innerLoopStep(cfg_.params, scheme, InnerLoopInputs{T_F_P_meas_, T_F_P_desired_}, hybrid_);
  const JointVelocitySolution js =
      dampedInverse(arm_state_.J_G_R, flangeTwistFromFileTwist(twist_F, arm_state_.T_G_R, cfg_.geometry.T_R_F), cfg_.dls);
  const SanitizedCommand s =
      sanitizeJointVelocity(js.qdot, qdot_prev_, cfg_.arm, cfg_.sanitizer, cfg_.params.inner_period);
  if (s.non_finite) freeze(FreezeReason::kNonFiniteCommand);
  qdot_cmd_ = s.qdot;
  command_ready_ = verdict_ != Verdict::kFreeze;
  // Command sanity for the next supervision: finite, within the arm's speed limits.
  last_command_finite_ = qdot_cmd_.allFinite();
  last_command_speed_ratio_ = 0.0;
  for (int i = 0; i < kArmJoints; ++i) {
    const double limit = cfg_.arm.limits[static_cast<std::size_t>(i)].max_speed;
    last_command_speed_ratio_ = std::fmax(last_command_speed_ratio_, std::fabs(qdot_cmd_[i]) / limit);
  }
  record_.twist_F = twist_F.vector();
  record_.condition = js.condition;
  record_.rate_limited = s.rate_limited;
}

void ControllerApp::actuate() {
  if (verdict_ == Verdict::kFreeze || !command_ready_) {
    dev_.arm.stop();
    qdot_prev_.setZero();
    return;
  }
  std::array<double, 6> v{};
  for (int i = 0; i < kArmJoints; ++i) v[static_cast<std::size_t>(i)] = qdot_cmd_[i];
  dev_.arm.commandJointVelocity(v);
  qdot_prev_ = qdot_cmd_;
}

void ControllerApp::publish(std::uint64_t tick, std::int64_t now_ns) {
  record_.tick = tick;
  record_.t_ns = now_ns;
  record_.p_meas << T_F_P_meas_.t, rotationVector(T_F_P_meas_.R);
  record_.error = hybrid_.last_error;
  record_.qdot = command_ready_ ? qdot_cmd_ : JointVector::Zero();
  record_.p_adm = hybrid_.outer.p_adm;
  record_.wrench_F = wrench_F_.vector();
  record_.ptm_status = static_cast<std::uint8_t>(ptm_solution_.status);
  record_.ptm_iterations = static_cast<std::uint8_t>(ptm_solution_.iterations);
  record_.verdict = verdict_;
  record_.reason = reason_;
  record_.state = proc_state_;
  record_.transition = transition_;
  transition_ = fsm::Transition::kNone;
  record_.depth = depth_;
  record_.desired_force = proc_out_.desired_force;
  record_.spin_rpm = proc_out_.spin_rpm;
  record_.apex_warning =
      cfg_.canal != nullptr && depth_ >= cfg_.canal->length_mm * 1e-3 - cfg_.apex_warning_distance;
  dev_.telemetry.push(&record_, sizeof record_);
}

}  // namespace dentibot::firmware
