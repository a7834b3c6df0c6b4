#include "dentibot/fsm/procedure_state_machine.h"

#include <algorithm>

namespace dentibot::fsm {

const char* toString(ProcedureState s) {
  switch (s) {
    case ProcedureState::kIdle: return "idle";
    case ProcedureState::kInsertion: return "insertion";
    case ProcedureState::kCleaningShaping: return "cleaning-shaping";
    case ProcedureState::kReverse: return "reverse";
    case ProcedureState::kDisengage: return "disengage";
    case ProcedureState::kHrcWait: return "hrc-wait";
    case ProcedureState::kFrozen: return "frozen";
  }
  return "unknown";
}

const char* toString(SafetyVerdict v) {
  switch (v) {
    case SafetyVerdict::kOk: return "ok";
    case SafetyVerdict::kHrc: return "hrc";
    case SafetyVerdict::kFreeze: return "freeze";
  }
  return "unknown";
}

const char* toString(Transition t) {
  switch (t) {
    case Transition::kNone: return "none";
    case Transition::kFreeze: return "freeze";
    case Transition::kHrcBySupervisor: return "hrc-supervisor";
    case Transition::kHrcStringsNearLimit: return "hrc-strings-near-limit";
    case Transition::kHrcTorqueAgain: return "hrc-torque-again";
    case Transition::kHrcByOperator: return "hrc-operator-stop";
    case Transition::kStart: return "start";
    case Transition::kContactForce: return "contact-force";
    case Transition::kPreviousDepth: return "previous-depth";
    case Transition::kTorqueOverLimit: return "torque-over-limit";
    case Transition::kApexReached: return "apex-reached";
    case Transition::kFlushNeeded: return "flush-needed";
    case Transition::kReverseDone: return "reverse-done";
    case Transition::kDisengaged: return "disengaged";
    case Transition::kResume: return "resume";
    case Transition::kEndFromHrc: return "end-from-hrc";
    case Transition::kAcknowledgeFreeze: return "acknowledge-freeze";
    case Transition::kWorkingLength: return "working-length";
  }
  return "unknown";
}

bool torqueOverLimit(const ProcedureConfig& c, const ProcedureInputs& in) {
  const double rising = in.axial_torque_rate > 0.0 ? in.axial_torque_rate : 0.0;
  return in.axial_torque > c.torque_limit ||
         in.axial_torque + rising * c.torque_prediction_horizon > c.torque_prediction_limit;
}

bool guardHolds(const ProcedureConfig& c, Guard g, ProcedureState /*state*/, const ProcedureInputs& in,
                const ProcedureTimers& t) {
  const bool safe_to_automate = in.ptm_ready && in.verdict == SafetyVerdict::kOk && !in.strings_near_limit;
  switch (g) {
    case Guard::kVerdictFreeze: return in.verdict == SafetyVerdict::kFreeze;
    case Guard::kVerdictHrc: return in.verdict == SafetyVerdict::kHrc;
    case Guard::kStringsNearLimit: return in.strings_near_limit;
    case Guard::kTorqueAgainAfterReverse:
      return t.reverses > 0 && t.since_reverse < c.retry_window && torqueOverLimit(c, in);
    case Guard::kOperatorStop: return in.command == OperatorCommand::kStop;
    case Guard::kStartAllowed: return in.command == OperatorCommand::kStart && safe_to_automate;
    case Guard::kContactForceDetected: return in.axial_force >= c.contact_force_fraction * c.insertion_force;
    case Guard::kPreviousDepthReached:
      return t.previous_depth > c.depth_tolerance && in.depth >= t.previous_depth - c.depth_tolerance;
    case Guard::kTorqueOverLimit: return torqueOverLimit(c, in);
    case Guard::kOperatorApex: return in.command == OperatorCommand::kApexReached;
    case Guard::kOperatorFlush: return in.command == OperatorCommand::kFlushNeeded;
    case Guard::kReverseTimeUp: return t.in_state >= c.reverse_duration;
    case Guard::kBackAtEntrance: return in.depth <= c.depth_tolerance;
    case Guard::kResumeAllowed: return in.command == OperatorCommand::kResume && safe_to_automate;
    case Guard::kOperatorEnd: return in.command == OperatorCommand::kEndTreatment;
    case Guard::kWorkingLengthReached:
      return in.working_length > c.depth_tolerance && in.depth >= in.working_length - c.depth_tolerance;
    case Guard::kFreezeAcknowledged:
      // The dentist acknowledges and the supervisor no longer freezes (HRC
      // allowed: the arm is hand-guided from Idle, the file stopped).
      return in.command == OperatorCommand::kAcknowledge && in.verdict != SafetyVerdict::kFreeze;
  }
  return false;
}

ProcedureStep step(const ProcedureConfig& c, ProcedureState state, const ProcedureInputs& in,
                   const ProcedureTimers& t) {
  ProcedureStep out;
  out.next = state;
  for (std::size_t i = 0; i < kTransitionTable.size(); ++i) {
    const TransitionRow& row = kTransitionTable[i];
    if ((row.from_mask & bit(state)) == 0 || !guardHolds(c, row.guard, state, in, t)) continue;
    out.next = row.to;
    out.transition = row.transition;
    out.row = static_cast<int>(i);
    out.record_desired_pose = row.transition == Transition::kStart || row.transition == Transition::kResume;
    return out;
  }
  return out;
}

ProcedureTimers advanceTimers(const ProcedureConfig& c, ProcedureState before, const ProcedureStep& s,
                              const ProcedureInputs& in, double dt, const ProcedureTimers& t) {
  ProcedureTimers n = t;
  const bool moved = s.transition != Transition::kNone;
  n.in_state = moved ? 0.0 : t.in_state + dt;
  n.since_reverse = s.transition == Transition::kReverseDone ? 0.0 : t.since_reverse + dt;
  const bool automated_before = (kAutomaticStates & bit(before)) != 0;
  if (automated_before) n.round_max_depth = std::max(t.round_max_depth, in.depth);
  switch (s.transition) {
    case Transition::kStart:
    case Transition::kResume:
      n.reverses = 0;
      n.force_step = 0;
      n.low_torque = 0.0;
      n.round_max_depth = in.depth;
      n.since_reverse = 1e9;
      break;
    case Transition::kContactForce:
    case Transition::kPreviousDepth:
      n.force_step = 0;
      n.low_torque = 0.0;
      break;
    case Transition::kTorqueOverLimit:
      ++n.reverses;
      n.low_torque = 0.0;
      break;
    case Transition::kReverseDone:
      n.low_torque = 0.0;
      break;
    case Transition::kDisengaged:
      n.previous_depth = std::max(t.previous_depth, n.round_max_depth);
      break;
    case Transition::kNone:
      if (before == ProcedureState::kCleaningShaping) {
        // The force steps up after each interval with the torque below the limit.
        n.low_torque = in.axial_torque < c.torque_limit ? t.low_torque + dt : 0.0;
        if (n.low_torque >= c.force_step_interval) {
          n.force_step = std::min(t.force_step + 1, static_cast<int>(c.force_steps.size()) - 1);
          n.low_torque = 0.0;
        }
      }
      break;
    default:
      break;
  }
  return n;
}

ProcedureOutputs procedureOutputs(const ProcedureConfig& c, ProcedureState state, const ProcedureTimers& t) {
  ProcedureOutputs o;
  const int k = std::clamp(t.force_step, 0, static_cast<int>(c.force_steps.size()) - 1);
  switch (state) {
    case ProcedureState::kIdle:
    case ProcedureState::kHrcWait: o.mode = ControlMode::kHrc; break;
    case ProcedureState::kFrozen: o.mode = ControlMode::kHalted; break;
    case ProcedureState::kInsertion:
      o = {ControlMode::kAutomatic, c.insertion_force, 0.0, true, true};
      break;
    case ProcedureState::kCleaningShaping:
      o = {ControlMode::kAutomatic, c.force_steps[static_cast<std::size_t>(k)], c.cutting_speed_rpm, true, true};
      break;
    case ProcedureState::kReverse:
      // Backwards rotation backs the file out by itself; no feed force meanwhile (our choice).
      o = {ControlMode::kAutomatic, 0.0, -c.reverse_speed_rpm, true, true};
      break;
    case ProcedureState::kDisengage:
      o = {ControlMode::kAutomatic, c.disengage_force, -c.reverse_speed_rpm, true, true};
      break;
  }
  return o;
}

}  // namespace dentibot::fsm
