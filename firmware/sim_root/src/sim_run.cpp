#include "dentibot/firmware/sim_run.h"

#include <chrono>
#include <cmath>

#include "dentibot/drivers/ati_netcan_driver.h"
#include "dentibot/drivers/meca500_driver.h"
#include "dentibot/drivers/string_pot_driver.h"
#include "dentibot/firmware/telemetry_ring.h"
#include "dentibot/sim/plant.h"

namespace dentibot::firmware {

using namespace control;

const char* toString(FaultClass c) {
  switch (c) {
    case FaultClass::kNone: return "none";
    case FaultClass::kPotOpen: return "pot-open";
    case FaultClass::kPotStuck: return "pot-stuck";
    case FaultClass::kPotSpike: return "pot-spike";
    case FaultClass::kArmErrorReply: return "arm-error-reply";
    case FaultClass::kArmDisconnect: return "arm-disconnect";
    case FaultClass::kArmStall: return "arm-stall";
    case FaultClass::kAtiBusDrop: return "ati-bus-drop";
    case FaultClass::kAtiStatusError: return "ati-status-error";
    case FaultClass::kPatientJerk: return "patient-jerk";
    case FaultClass::kArmNanRecord: return "arm-nan-record";
    case FaultClass::kExecutiveOverrun: return "executive-overrun";
    case FaultClass::kCanalObstruction: return "canal-obstruction";
  }
  return "unknown";
}

const char* toString(Scenario s) {
  switch (s) {
    case Scenario::kStatic: return "static";
    case Scenario::kAlignmentCircle: return "alignment-circle";
    case Scenario::kLinearRamp: return "linear-ramp";
    case Scenario::kRandom: return "random";
  }
  return "unknown";
}

namespace {

// The executive's view of the controller, with a fault seam: the next run of
// one task takes 15 ms of the (simulated) clock, as when the CPU is taken
// away; the executive's own timing checks must see it.
struct StallingApp {
  ControllerApp& app;
  sim::SimulatedClock& clock;
  bool stall_pending = false;
  TaskId stall_task = TaskId::kControl;
  void runTask(TaskId id, std::uint64_t tick, std::int64_t now_ns) {
    app.runTask(id, tick, now_ns);
    if (stall_pending && stall_task == id) {
      stall_pending = false;
      clock.sleepUntil(clock.now() + 15'000'000);
    }
  }
  void onTimingFaults(const TimingFaults& f) { app.onTimingFaults(f); }
  bool keepRunning() const { return app.keepRunning(); }
};


// Working configuration of the arm: flange pointing down, wrist away from q5 = 0.
JointVector workingPose() {
  JointVector q;
  q << 0.0, degToRad(15.0), degToRad(25.0), 0.0, degToRad(50.0), 0.0;
  return q;
}

void writeTraceHeader(std::FILE* f) {
  std::fprintf(f,
               "t_s,verdict,reason,ptm_status,ptm_iterations,"
               "true_ex_mm,true_ey_mm,true_ez_mm,true_erx_deg,true_ery_deg,true_erz_deg,"
               "est_ex_mm,est_ey_mm,est_ez_mm,est_erx_deg,est_ery_deg,est_erz_deg,"
               "vx_mm_s,vy_mm_s,vz_mm_s,wx_deg_s,wy_deg_s,wz_deg_s,"
               "qd1_deg_s,qd2_deg_s,qd3_deg_s,qd4_deg_s,qd5_deg_s,qd6_deg_s,condition,rate_limited,"
               "f_x_N,f_y_N,f_z_N,tau_x_mNm,tau_y_mNm,tau_z_mNm,state,depth_mm,desired_force_N,spin_rpm");
  for (const TaskSpec& t : kTaskTable) std::fprintf(f, ",%s_ns", t.name);
  std::fprintf(f, "\n");
}

}  // namespace

sim::StringPotAdcConfig simulatedPotAdc(SensorRealism sensors, std::uint32_t seed) {
  const bool ideal = sensors == SensorRealism::kIdeal;
  sim::StringPotAdcConfig adc;
  const PtmStroke stroke = PtmSolver::strokeAt(ptmPublishedGeometry(), ptmNominalPose(), 0.019);
  for (std::size_t i = 0; i < 6; ++i) adc.fixed_length_m[i] = stroke.nominal_length[static_cast<int>(i)] - 0.019;
  adc.resolution_m = ideal ? 0.0 : 0.2e-3;
  adc.noise_m = ideal ? 0.0 : 0.05e-3;
  adc.bits = ideal ? 24 : 12;
  adc.seed = seed;
  return adc;
}

drivers::StringPotCalibration potCalibrationFor(const sim::StringPotAdc& adc) {
  drivers::StringPotCalibration cal;
  for (std::size_t i = 0; i < 6; ++i) {
    cal.channel[i].fixed_length_m = adc.config().fixed_length_m[i];
    cal.channel[i].metres_per_volt = adc.metresPerVolt();
  }
  cal.min_valid_count = 1;  // the end stops read as 0 and full scale
  cal.max_valid_count = (1 << adc.config().bits) - 2;
  return cal;
}

SimRunResult runSimulation(const SimRunConfig& cfg) {
  const auto wall0 = std::chrono::steady_clock::now();
  const bool ideal = cfg.sensors == SensorRealism::kIdeal;
  const double period = 1.0 / cfg.inner_rate_hz;

  // --- Plant (the truth).
  sim::PlantConfig pc;
  pc.arm.model = ideal ? meca500R3Nominal() : sim::perturbedArmModel(meca500R3Nominal(), cfg.seed, 0.3e-3, degToRad(0.3));
  pc.dt = std::fmin(1e-3, period);
  pc.arm.transport_delay_steps = static_cast<int>(std::lround(period / pc.dt));  // one controller tick
  pc.q0 = workingPose();
  pc.meca.start_activated_and_homed = true;  // activated and homed at power-up, before the procedure
  pc.T_B_A_start = ptmNominalPose();
  // The tooth: canal entrance insertion_depth above the nominal file tip,
  // canal axis along the file (what 3-D imaging gives the controller too).
  if (cfg.canal != nullptr) {
    pc.geometry = nominalSystemGeometry(cfg.insertion_depth);
    pc.canal = cfg.canal;
  }
  pc.file_size = cfg.file_size;
  pc.cutting = cfg.wall == WallMaterial::kDentin ? sim::CuttingConfig{} : sim::CuttingConfig::resinBlock();
  switch (cfg.scenario) {
    case Scenario::kStatic: pc.motion = sim::PatientMotionKind::kStatic; break;
    case Scenario::kAlignmentCircle: pc.motion = sim::PatientMotionKind::kSlantedCircle; break;
    case Scenario::kLinearRamp: pc.motion = sim::PatientMotionKind::kLinearRamp; break;
    case Scenario::kRandom: pc.motion = sim::PatientMotionKind::kRandom; break;
  }
  pc.circle.mean_speed = cfg.patient_speed;
  // The 1-D platform pushes along x of the file frame: that direction in
  // the platform's frame {A} at rest.
  pc.ramp.direction_A = (pc.geometry.T_F_B().R * pc.T_B_A_start.R).transpose() * Vec3::UnitX();
  pc.ramp.speed = cfg.patient_speed;
  pc.ramp.start = cfg.ramp_start;
  pc.ramp.duration = cfg.ramp_duration;
  pc.random.max_speed = cfg.patient_speed;
  pc.random.seed = cfg.seed;
  pc.adc = simulatedPotAdc(cfg.sensors, cfg.seed);
  pc.ati.seed = cfg.seed;
  if (!ideal) {
    pc.mount_angle_error = degToRad(2.0);
    pc.ati.force_noise = 0.003;
    pc.ati.torque_noise = 0.06e-3;
    pc.ati.gauge_bias = {180, -240, 95, -60, 310, -150};
  }
  sim::Plant plant(pc);
  plant.setFileSpeed(cfg.file_speed_rpm * 2.0 * kPi / 60.0);
  sim::SimulatedClock clock(plant);

  // --- Devices through the HAL, the real pot driver on the simulated ADC.
  drivers::Meca500DriverConfig meca_cfg;
  meca_cfg.monitoring_interval_s = period;  // one joint record per controller tick
  meca_cfg.stale_after_ns = static_cast<hal::TimeNs>(std::llround(3 * period * 1e9));
  drivers::Meca500Driver arm_port(plant.armChannelHostSide(), clock, meca_cfg);
  drivers::StringPotDriver pots(plant.adc(), potCalibrationFor(plant.adc()));
  drivers::AtiNetCanDriver wrench(plant.canHostSide(), clock, drivers::AtiDriverConfig{});
  SpscRing<ControllerRecord, 64> ring;

  // --- Controller.
  ControllerConfig cc;
  cc.scheme = cfg.scheme;
  cc.geometry = pc.geometry;
  if (cfg.k_f >= 0) cc.params.k_f_x = cc.params.k_f_y = cfg.k_f;
  if (cfg.k_a_lateral >= 0) cc.params.admittance[0].k_a = cc.params.admittance[1].k_a = cfg.k_a_lateral;
  if (!cfg.admittance_deadband) cc.params.admittance_deadband.setZero();
  cc.pose_filter.theta = cfg.pose_filter_theta;
  if (!cfg.lateral_gain_schedule) cc.max_lateral_loop_gain = 0.0;
  // Start-up gravity calibration (SPEC 4.2): readings of the board in free
  // air at a dozen arm orientations around the working pose, identified by
  // least squares; the controller keeps only what it identified.
  {
    std::array<GravitySample, 12> samples;
    const ArmKinematics nominal(meca500R3Nominal());
    for (std::size_t j = 0; j < samples.size(); ++j) {
      JointVector q = pc.q0;
      q[3] += degToRad(40.0) * std::sin(1.3 * static_cast<double>(j));
      q[4] += degToRad(35.0) * std::cos(0.9 * static_cast<double>(j));
      q[5] += degToRad(60.0) * std::sin(2.1 * static_cast<double>(j) + 0.4);
      const Mat3 R_true = ArmKinematics(pc.arm.model).forward(q).R;
      const auto sg = plant.atiBoard().gaugesFor(plant.gravityWrenchAt(R_true));
      std::array<double, 6> ft{};
      drivers::ati::gaugesToWrench(plant.atiBoard().calibration(), sg, {}, ft);
      samples[j] = GravitySample{nominal.forward(q).R, Wrench{Vec3(ft[0], ft[1], ft[2]), Vec3(ft[3], ft[4], ft[5])}};
    }
    const GravityIdentification id = identifyGravity(samples, cc.geometry.T_R_S.R);
    if (id.ok()) cc.gravity = id.params;
  }
  cc.params.inner_period = period;
  cc.supervisor.max_data_age_ns = static_cast<std::int64_t>(std::llround(2 * period * 1e9));
  cc.supervisor.check_patient_speed = cfg.patient_speed_check;
  cc.run_procedure = cfg.procedure;
  cc.canal = cfg.canal;
  fsm::ProcedureState observed_state = fsm::ProcedureState::kIdle;  // what the dentist sees on the GUI
  sim::SimHandpiece handpiece(plant, clock);
  sim::SimDentist dentist(plant, clock, observed_state, cfg.dentist);
  ControllerDevices devices{arm_port, pots, wrench, ring};
  if (cfg.procedure) {
    devices.handpiece = &handpiece;
    devices.operator_input = &dentist;
  }
  ControllerApp app(devices, cc);
  ExecutiveConfig ec;
  ec.period_ns = static_cast<std::int64_t>(std::llround(period * 1e9));
  ec.outer_divider = static_cast<int>(std::lround(cc.params.outer_period / period));
  CyclicExecutive exec(clock, ec);
  StallingApp stalling{app, clock, false, TaskId::kControl};

  SimRunResult res;
  res.predicted_lag_error = cfg.patient_speed / cc.params.pd[0].k_p;
  if (cfg.trace_csv != nullptr) writeTraceHeader(cfg.trace_csv);
  const Transform T_F_P_start = plant.trueToothInFile();
  const auto ticks = static_cast<std::uint64_t>(std::llround(cfg.duration / period));
  VerdictChange last_verdict;
  bool fault_done = false;
  double sum_t2 = 0, sum_r2 = 0;
  std::array<double, 6> sum_axis2{}, sum_abs_w{};
  auto last_progress = wall0;
  for (std::uint64_t k = 0; k < ticks; ++k) {
    if (cfg.procedure && cfg.end_with_treatment && dentist.endedAt() >= 0 && plant.time() >= dentist.endedAt() + 0.5) {
      break;
    }
    // After a FREEZE the dentist takes over: a procedure run ends 0.5 s later
    // (the arm at rest), so its figures are the controller's, not those of a
    // patient moving on against a halted arm.
    if (cfg.procedure && cfg.end_with_treatment && res.freeze_time >= 0 && plant.time() >= res.freeze_time + 0.5) break;
    if (cfg.open_pot_at >= 0 && plant.time() >= cfg.open_pot_at) plant.adc().setOpenChannel(cfg.open_pot_channel);
    if (cfg.fault.fault != FaultClass::kNone && !fault_done && plant.time() >= cfg.fault.at) {
      fault_done = true;
      const int ch = cfg.fault.channel;
      switch (cfg.fault.fault) {
        case FaultClass::kNone: break;
        case FaultClass::kPotOpen: plant.adc().setOpenChannel(ch); break;
        case FaultClass::kPotStuck: plant.adc().setStuckChannel(ch); break;
        case FaultClass::kPotSpike: plant.adc().addSpike(ch, 200, 20); break;
        case FaultClass::kArmErrorReply: plant.meca().injectError(plant.time()); break;
        case FaultClass::kArmDisconnect: plant.armLink().disconnect(); break;
        case FaultClass::kArmStall: plant.meca().setMonitoringPaused(true); break;
        case FaultClass::kAtiBusDrop: plant.setCanDropToHost(true); break;
        case FaultClass::kAtiStatusError: plant.atiBoard().setStatusWord(0x8001); break;
        case FaultClass::kArmNanRecord: plant.meca().setCorruptJointRecords(true); break;
        case FaultClass::kExecutiveOverrun: stalling.stall_pending = true; break;
        case FaultClass::kCanalObstruction: plant.addObstruction(0.05e-3 * 1e3 * (ch % 6 + 1), 30e-3); break;
        case FaultClass::kPatientJerk: {
          Vec3 v = Vec3::Zero();
          v[ch % 3] = 10e-3;
          plant.addPatientJerk(plant.time(), v, 0.5);
          break;
        }
      }
    }
    if (cfg.arm_error_at >= 0 && plant.time() >= cfg.arm_error_at && !plant.meca().inError() &&
        res.freeze_time < 0) {
      plant.meca().injectError(plant.time());
    }
    if (cfg.procedure) dentist.guide();
    exec.run(stalling, 1);
    // The record of this tick, with the plant's truth at the same instant.
    ControllerRecord r;
    bool have = false;
    while (ring.pop(r)) have = true;
    if (!have) continue;
    const Vec6 e = toothPoseError(plant.trueToothInFile(), T_F_P_start);
    const double et = e.head<3>().norm(), er = e.tail<3>().norm();
    sum_t2 += et * et;
    sum_r2 += er * er;
    const Vec6 w = plant.contact().wrench_F.vector();
    for (std::size_t i = 0; i < 6; ++i) {
      sum_axis2[i] += e[static_cast<int>(i)] * e[static_cast<int>(i)];
      sum_abs_w[i] += std::fabs(w[static_cast<int>(i)]);
      res.max_abs_wrench[i] = std::fmax(res.max_abs_wrench[i], std::fabs(w[static_cast<int>(i)]));
    }
    res.max_translation_error = std::fmax(res.max_translation_error, et);
    res.max_rotation_error = std::fmax(res.max_rotation_error, er);
    ++res.ticks;
    if (r.verdict == Verdict::kFreeze && res.freeze_time < 0) res.freeze_time = static_cast<double>(r.t_ns) * 1e-9;
    if (r.verdict == Verdict::kHrc) ++res.hrc_ticks;
    observed_state = r.state;
    if (r.verdict != last_verdict.verdict || r.reason != last_verdict.reason) {
      if (res.verdict_changes < static_cast<int>(res.verdict_log.size())) {
        res.verdict_log[static_cast<std::size_t>(res.verdict_changes)] = {static_cast<double>(r.t_ns) * 1e-9, r.verdict, r.reason};
      }
      ++res.verdict_changes;
      last_verdict = {0, r.verdict, r.reason};
    }
    if (r.apex_warning && res.first_apex_warning < 0) res.first_apex_warning = static_cast<double>(r.t_ns) * 1e-9;
    if (r.verdict != Verdict::kOk && res.first_non_ok < 0) {
      res.first_non_ok = static_cast<double>(r.t_ns) * 1e-9;
      res.first_non_ok_reason = r.reason;
    }
    res.max_true_axial_torque = std::fmax(res.max_true_axial_torque, std::fabs(plant.contact().wrench_F.tau.z()));
    if (r.transition != fsm::Transition::kNone) {
      if (res.timeline_count < static_cast<int>(res.timeline.size())) {
        StateChange& sc = res.timeline[static_cast<std::size_t>(res.timeline_count)];
        sc.t = static_cast<double>(r.t_ns) * 1e-9;
        sc.from = res.final_state;
        sc.to = r.state;
        sc.transition = r.transition;
        sc.depth = r.depth;
      }
      ++res.timeline_count;
      if (r.transition == fsm::Transition::kTorqueOverLimit) ++res.reverse_events;
    }
    res.final_state = r.state;
    if (res.fracture_time < 0 && plant.shaping().fractured()) res.fracture_time = plant.time();
    if (res.ledge_time < 0 && plant.shaping().ledge()) res.ledge_time = plant.time();
    res.max_apical_force = std::fmax(res.max_apical_force, -plant.contact().wrench_F.f.z());
    if (cfg.canal != nullptr) {
      const Transform T_P_F = plant.trueToothInFile().inverse();
      res.max_true_depth = std::fmax(res.max_true_depth,
                                     insertionDepth(*cfg.canal, T_P_F.apply(Vec3(0, 0, pc.file.working_length))));
    }
    res.max_abs_cutting_torque = std::fmax(res.max_abs_cutting_torque, std::fabs(plant.cutting().torque));
    res.max_patient_speed_estimate = std::fmax(res.max_patient_speed_estimate, app.patientSpeed());
    res.max_patient_angular_speed_estimate = std::fmax(res.max_patient_angular_speed_estimate, app.patientAngularSpeed());
    if (static_cast<double>(r.t_ns) * 1e-9 > 0.5) {  // after the sensor's start-up
      res.max_free_air_force = std::fmax(res.max_free_air_force, r.wrench_F.head<3>().norm());
      res.max_free_air_torque = std::fmax(res.max_free_air_torque, r.wrench_F.tail<3>().norm());
    }
    if (res.freeze_time >= 0 && plant.time() > res.freeze_time + period + 0.2) {
      // The arm decelerates through its lag; 0.2 s later it must be at rest.
      res.max_joint_speed_after_freeze = std::fmax(res.max_joint_speed_after_freeze, plant.arm().qdot().cwiseAbs().maxCoeff());
    }
    if (cfg.trace_csv != nullptr) {
      std::FILE* f = cfg.trace_csv;
      std::fprintf(f, "%.4f,%s,%s,%s,%u", static_cast<double>(r.t_ns) * 1e-9, toString(r.verdict), toString(r.reason), toString(static_cast<PtmStatus>(r.ptm_status)), unsigned(r.ptm_iterations));
      for (int i = 0; i < 6; ++i) std::fprintf(f, ",%.5f", i < 3 ? e[i] * 1e3 : radToDeg(e[i]));
      for (int i = 0; i < 6; ++i) std::fprintf(f, ",%.5f", i < 3 ? r.error[i] * 1e3 : radToDeg(r.error[i]));
      for (int i = 0; i < 6; ++i) std::fprintf(f, ",%.5f", i < 3 ? r.twist_F[i] * 1e3 : radToDeg(r.twist_F[i]));
      for (int i = 0; i < 6; ++i) std::fprintf(f, ",%.5f", radToDeg(r.qdot[i]));
      std::fprintf(f, ",%.3f,%d", r.condition, r.rate_limited ? 1 : 0);
      for (int i = 0; i < 6; ++i) std::fprintf(f, ",%.5f", i < 3 ? r.wrench_F[i] : r.wrench_F[i] * 1e3);
      std::fprintf(f, ",%s,%.4f,%.3f,%.1f", fsm::toString(r.state), r.depth * 1e3, r.desired_force, r.spin_rpm);
      for (const TaskStats& t : exec.stats().tasks) std::fprintf(f, ",%lld", static_cast<long long>(t.last_ns));
      std::fprintf(f, "\n");
    }
    if (cfg.progress != nullptr) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last_progress > std::chrono::milliseconds(300) || k + 1 == ticks) {
        last_progress = now;
        std::fprintf(cfg.progress, "  t %7.2f s  %-6s  %-16s  tracking error %.3f mm %.3f deg  depth %.2f mm  |f_z| %.2f N  |tau_z| %.2f mN*m\n",
                     static_cast<double>(r.t_ns) * 1e-9, toString(r.verdict),
                     cfg.procedure ? fsm::toString(r.state) : "fixed scheme", et * 1e3, radToDeg(er), r.depth * 1e3,
                     std::fabs(r.wrench_F[2]), std::fabs(r.wrench_F[5]) * 1e3);
        std::fflush(cfg.progress);
      }
    }
  }
  if (res.ticks > 0) {
    res.rms_translation_error = std::sqrt(sum_t2 / static_cast<double>(res.ticks));
    res.rms_rotation_error = std::sqrt(sum_r2 / static_cast<double>(res.ticks));
    for (std::size_t i = 0; i < 6; ++i) {
      res.rms_axis_error[i] = std::sqrt(sum_axis2[i] / static_cast<double>(res.ticks));
      res.mean_abs_wrench[i] = sum_abs_w[i] / static_cast<double>(res.ticks);
    }
  }
  res.treatment_ended_at = dentist.endedAt();
  res.rounds_started = dentist.roundsStarted();
  res.apex_signals = dentist.apexSignals();
  res.canal_volume_before = plant.shaping().initialVolume();
  res.canal_volume_after = plant.shaping().volume();
  res.file_fractured = plant.shaping().fractured();
  res.ledge = plant.shaping().ledge();
  res.removed_volume = plant.shaping().volume() - plant.shaping().initialVolume();
  res.ptm_failures = app.ptmFailures();
  res.verdict = app.verdict();
  res.reason = app.freezeReason();
  res.executive = exec.stats();
  res.telemetry_dropped = ring.dropped();
  res.wrench_reinits = wrench.reinits();
  res.fault_onset = plant.obstructionOnset();
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace dentibot::firmware
