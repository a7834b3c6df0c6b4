#include "dentibot/fsm/safety_supervisor.h"

#include <cmath>

namespace dentibot::fsm {

const char* toString(SafetyReason r) {
  switch (r) {
    case SafetyReason::kNone: return "none";
    case SafetyReason::kStaleArm: return "stale-arm";
    case SafetyReason::kArmError: return "arm-error";
    case SafetyReason::kStaleWrench: return "stale-wrench";
    case SafetyReason::kWrenchDevice: return "wrench-device";
    case SafetyReason::kStalePtm: return "stale-ptm";
    case SafetyReason::kPtmDevice: return "ptm-device";
    case SafetyReason::kPtmSolver: return "ptm-solver";
    case SafetyReason::kPtmImplausible: return "ptm-implausible";
    case SafetyReason::kNonFiniteMeasurement: return "non-finite-measurement";
    case SafetyReason::kNonFiniteCommand: return "non-finite-command";
    case SafetyReason::kCommandOverLimit: return "command-over-limit";
    case SafetyReason::kTimingFault: return "timing-fault";
    case SafetyReason::kPatientTooFast: return "patient-too-fast";
    case SafetyReason::kPatientTurningTooFast: return "patient-turning-too-fast";
    case SafetyReason::kApicalForceLimit: return "apical-force-limit";
    case SafetyReason::kAxialTorqueLimit: return "axial-torque-limit";
    case SafetyReason::kApicalForceNearLimit: return "apical-force-near-limit";
    case SafetyReason::kAxialTorqueNearLimit: return "axial-torque-near-limit";
    case SafetyReason::kStringsNearLimit: return "strings-near-limit";
    case SafetyReason::kInternalError: return "internal-error";
    case SafetyReason::kCommandRefused: return "command-refused";
    case SafetyReason::kOperatorInputLost: return "operator-input-lost";
    case SafetyReason::kRecorderLoss: return "recorder-loss";
    case SafetyReason::kFileFracture: return "file-fracture";
    case SafetyReason::kPtmInconsistent: return "ptm-inconsistent";
    case SafetyReason::kLedge: return "ledge";
  }
  return "unknown";
}

namespace {

// A feed in use that has started must be healthy and fresh.
SafetyReason feedFault(const SupervisorConfig& c, const DataFeed& f, SafetyReason stale, SafetyReason device) {
  if (!f.required || !f.started) return SafetyReason::kNone;
  if (!f.device_ok) return device;
  if (f.age_ns > c.max_data_age_ns) return stale;
  return SafetyReason::kNone;
}

// The executive's timing: a tick too late, or too many faulted ticks in the window.
bool timingFault(const SupervisorConfig& c, const SupervisorInputs& in) {
  return in.tick_lateness_ns > c.max_tick_lateness_ns || in.recent_timing_faults > c.max_timing_faults_in_window;
}

}  // namespace

SupervisorVerdict supervise(const SupervisorConfig& c, const SupervisorInputs& in) {
  auto freeze = [](SafetyReason r) { return SupervisorVerdict{SafetyVerdict::kFreeze, r}; };
  if (in.internal_error) return freeze(SafetyReason::kInternalError);
  // Devices and data, in the order they are sampled.
  for (const SafetyReason r : {feedFault(c, in.arm, SafetyReason::kStaleArm, SafetyReason::kArmError),
                               feedFault(c, in.wrench, SafetyReason::kStaleWrench, SafetyReason::kWrenchDevice),
                               feedFault(c, in.ptm, SafetyReason::kStalePtm, SafetyReason::kPtmDevice)}) {
    if (r != SafetyReason::kNone) return freeze(r);
  }
  if (in.command_refused) return freeze(SafetyReason::kCommandRefused);
  if (in.ptm.required && in.ptm.started && !in.ptm_solution_ok) return freeze(SafetyReason::kPtmSolver);
  if (in.ptm.required && in.ptm.started && !(in.string_step <= c.max_string_step)) {
    return freeze(SafetyReason::kPtmImplausible);
  }
  if (c.check_ptm_consistency && in.ptm.required && in.ptm.started && in.ptm_innovation_valid &&
      !(in.ptm_innovation <= c.ptm_innovation_limit)) {
    return freeze(SafetyReason::kPtmInconsistent);
  }
  if (!in.measurements_finite || !std::isfinite(in.apical_force) || !std::isfinite(in.axial_torque)) {
    return freeze(SafetyReason::kNonFiniteMeasurement);
  }
  if (const SupervisorVerdict v = checkCommand(c, in.command_finite, in.command_speed_ratio);
      v.verdict == SafetyVerdict::kFreeze) {
    return v;
  }
  if (timingFault(c, in)) return freeze(SafetyReason::kTimingFault);
  if (c.check_patient_speed && in.patient_tracked && in.patient_speed_valid) {
    const double scale = 1.0 + c.patient_speed_tolerance;
    if (!(in.patient_speed <= c.patient_speed_limit * scale)) return freeze(SafetyReason::kPatientTooFast);
    if (!(in.patient_angular_speed <= c.patient_angular_speed_limit * scale)) {
      return freeze(SafetyReason::kPatientTurningTooFast);
    }
  }
  if (in.apical_force >= c.apical_force_limit) return freeze(SafetyReason::kApicalForceLimit);
  if (in.axial_torque >= c.axial_torque_limit) return freeze(SafetyReason::kAxialTorqueLimit);
  if (c.check_file_fracture && in.file_cutting && in.loaded_ticks >= c.fracture_loaded_ticks &&
      in.axial_torque < c.fracture_residual_torque && in.apical_force < c.fracture_residual_push) {
    return freeze(SafetyReason::kFileFracture);
  }
  if (c.check_ledge && in.file_cutting && in.uncut_push_ticks >= c.ledge_ticks) return freeze(SafetyReason::kLedge);
  // HRC: the dentist takes over; the file stops rotating (turns back, if
  // its torque is the cause: ControllerApp::torqueRelief) and the arm yields.
  auto hrc = [](SafetyReason r) { return SupervisorVerdict{SafetyVerdict::kHrc, r}; };
  if (in.apical_force >= c.apical_force_limit - c.apical_force_margin) return hrc(SafetyReason::kApicalForceNearLimit);
  if (in.axial_torque >= c.axial_torque_limit - c.axial_torque_margin) return hrc(SafetyReason::kAxialTorqueNearLimit);
  if (in.ptm.required && in.ptm.started && in.stroke_margin < c.stroke_margin) return hrc(SafetyReason::kStringsNearLimit);
  if (in.operator_input_lost) return hrc(SafetyReason::kOperatorInputLost);
  if (in.recorder_lost) return hrc(SafetyReason::kRecorderLoss);
  return {};
}

bool freezeAllowsYield(SafetyReason r) {
  switch (r) {
    case SafetyReason::kStaleArm:
    case SafetyReason::kStaleWrench:
    case SafetyReason::kTimingFault:
    case SafetyReason::kStalePtm:
    case SafetyReason::kPtmDevice:
    case SafetyReason::kPtmSolver:
    case SafetyReason::kPtmImplausible:
    case SafetyReason::kPatientTooFast:
    case SafetyReason::kPatientTurningTooFast:
    case SafetyReason::kApicalForceLimit:
    case SafetyReason::kAxialTorqueLimit:
    case SafetyReason::kApicalForceNearLimit:
    case SafetyReason::kAxialTorqueNearLimit:
    case SafetyReason::kStringsNearLimit:
    case SafetyReason::kOperatorInputLost:
    case SafetyReason::kRecorderLoss:
    case SafetyReason::kFileFracture:
    case SafetyReason::kPtmInconsistent:
    case SafetyReason::kLedge: return true;
    case SafetyReason::kNone:
    case SafetyReason::kArmError:
    case SafetyReason::kWrenchDevice:
    case SafetyReason::kNonFiniteMeasurement:
    case SafetyReason::kNonFiniteCommand:
    case SafetyReason::kCommandOverLimit:
    case SafetyReason::kInternalError:
    case SafetyReason::kCommandRefused: return false;
  }
  return false;
}

bool yieldInputsTrustworthy(const SupervisorConfig& c, const SupervisorInputs& in) {
  // The supervisor's own checks of the two feeds the yield uses; started, as
  // there is nothing to yield to before the first sample.
  auto live = [&c](const DataFeed& f) {
    return f.started && feedFault(c, f, SafetyReason::kStaleArm, SafetyReason::kArmError) == SafetyReason::kNone;
  };
  return !in.internal_error && live(in.arm) && live(in.wrench) && !in.command_refused && in.measurements_finite &&
         std::isfinite(in.apical_force) && std::isfinite(in.axial_torque) &&
         checkCommand(c, in.command_finite, in.command_speed_ratio).verdict == SafetyVerdict::kOk && !timingFault(c, in);
}

SupervisorVerdict checkCommand(const SupervisorConfig& c, bool command_finite, double command_speed_ratio) {
  if (!command_finite || !std::isfinite(command_speed_ratio)) return {SafetyVerdict::kFreeze, SafetyReason::kNonFiniteCommand};
  if (command_speed_ratio > c.command_speed_tolerance) return {SafetyVerdict::kFreeze, SafetyReason::kCommandOverLimit};
  return {};
}

}  // namespace dentibot::fsm
