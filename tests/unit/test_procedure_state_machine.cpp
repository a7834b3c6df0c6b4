// The procedure state machine (SPEC 8), table-driven: every row of the
// transition table fires in some case below, the overrides take priority,
// and the transitions that must not happen do not. Then the timers (force
// steps, the retry window, the remembered depth) and a whole round.
#include <gtest/gtest.h>

#include <functional>
#include <set>
#include <string>
#include <vector>

#include "dentibot/fsm/procedure_state_machine.h"

using namespace dentibot::fsm;
using S = ProcedureState;
using T = Transition;
using C = OperatorCommand;

namespace {

struct Case {
  std::string name;
  S from;
  std::function<void(ProcedureInputs&, ProcedureTimers&)> set;
  S to;
  T transition;
};

ProcedureInputs nominal() {
  ProcedureInputs in;
  in.ptm_ready = true;
  in.axial_force = 0.1;
  in.axial_torque = 1e-3;
  in.depth = 3e-3;
  return in;
}

const std::vector<Case>& cases() {
  static const std::vector<Case> k = {
      // --- Idle
      {"idle start", S::kIdle, [](auto& in, auto&) { in.command = C::kStart; }, S::kInsertion, T::kStart},
      {"idle start without PTM", S::kIdle, [](auto& in, auto&) { in.command = C::kStart; in.ptm_ready = false; }, S::kIdle, T::kNone},
      {"idle start under HRC verdict", S::kIdle, [](auto& in, auto&) { in.command = C::kStart; in.verdict = SafetyVerdict::kHrc; }, S::kIdle, T::kNone},
      {"idle start with strings near limit", S::kIdle, [](auto& in, auto&) { in.command = C::kStart; in.strings_near_limit = true; }, S::kIdle, T::kNone},
      {"idle freeze", S::kIdle, [](auto& in, auto&) { in.verdict = SafetyVerdict::kFreeze; }, S::kFrozen, T::kFreeze},
      {"idle freeze beats start", S::kIdle, [](auto& in, auto&) { in.command = C::kStart; in.verdict = SafetyVerdict::kFreeze; }, S::kFrozen, T::kFreeze},
      {"idle HRC verdict stays", S::kIdle, [](auto& in, auto&) { in.verdict = SafetyVerdict::kHrc; }, S::kIdle, T::kNone},
      {"idle stop stays", S::kIdle, [](auto& in, auto&) { in.command = C::kStop; }, S::kIdle, T::kNone},
      {"idle apex stays", S::kIdle, [](auto& in, auto&) { in.command = C::kApexReached; }, S::kIdle, T::kNone},
      {"idle file change stays", S::kIdle, [](auto& in, auto&) { in.command = C::kFileChange; }, S::kIdle, T::kNone},
      {"idle end stays", S::kIdle, [](auto& in, auto&) { in.command = C::kEndTreatment; }, S::kIdle, T::kNone},
      {"idle high torque stays", S::kIdle, [](auto& in, auto&) { in.axial_torque = 0.02; }, S::kIdle, T::kNone},
      // --- Insertion
      {"insertion contact force", S::kInsertion, [](auto& in, auto&) { in.axial_force = 0.361; }, S::kCleaningShaping, T::kContactForce},
      {"insertion force just below", S::kInsertion, [](auto& in, auto&) { in.axial_force = 0.359; }, S::kInsertion, T::kNone},
      {"insertion previous depth", S::kInsertion, [](auto& in, auto& t) { t.previous_depth = 5e-3; in.depth = 4.85e-3; }, S::kCleaningShaping, T::kPreviousDepth},
      {"insertion short of previous depth", S::kInsertion, [](auto& in, auto& t) { t.previous_depth = 5e-3; in.depth = 4.7e-3; }, S::kInsertion, T::kNone},
      {"insertion no previous round", S::kInsertion, [](auto& in, auto& t) { t.previous_depth = 0; in.depth = 0; }, S::kInsertion, T::kNone},
      {"insertion working length", S::kInsertion, [](auto& in, auto&) { in.working_length = 10e-3; in.depth = 9.85e-3; }, S::kCleaningShaping, T::kWorkingLength},
      {"insertion short of the working length", S::kInsertion, [](auto& in, auto&) { in.working_length = 10e-3; in.depth = 9.7e-3; }, S::kInsertion, T::kNone},
      {"insertion without a canal model", S::kInsertion, [](auto& in, auto&) { in.working_length = 0; in.depth = 20e-3; }, S::kInsertion, T::kNone},
      {"insertion contact beats working length", S::kInsertion, [](auto& in, auto&) { in.working_length = 10e-3; in.depth = 10e-3; in.axial_force = 0.4; }, S::kCleaningShaping, T::kContactForce},
      {"c&s at the working length stays", S::kCleaningShaping, [](auto& in, auto&) { in.working_length = 10e-3; in.depth = 10e-3; }, S::kCleaningShaping, T::kNone},
      {"insertion freeze", S::kInsertion, [](auto& in, auto&) { in.verdict = SafetyVerdict::kFreeze; }, S::kFrozen, T::kFreeze},
      {"insertion HRC verdict", S::kInsertion, [](auto& in, auto&) { in.verdict = SafetyVerdict::kHrc; }, S::kHrcWait, T::kHrcBySupervisor},
      {"insertion strings near limit", S::kInsertion, [](auto& in, auto&) { in.strings_near_limit = true; }, S::kHrcWait, T::kHrcStringsNearLimit},
      {"insertion stop", S::kInsertion, [](auto& in, auto&) { in.command = C::kStop; }, S::kHrcWait, T::kHrcByOperator},
      {"insertion apex ignored", S::kInsertion, [](auto& in, auto&) { in.command = C::kApexReached; }, S::kInsertion, T::kNone},
      {"insertion torque ignored", S::kInsertion, [](auto& in, auto&) { in.axial_torque = 0.02; }, S::kInsertion, T::kNone},
      {"insertion start ignored", S::kInsertion, [](auto& in, auto&) { in.command = C::kStart; }, S::kInsertion, T::kNone},
      // --- Cleaning & shaping
      {"c&s torque over limit", S::kCleaningShaping, [](auto& in, auto&) { in.axial_torque = 8.01e-3; }, S::kReverse, T::kTorqueOverLimit},
      {"c&s torque at limit stays", S::kCleaningShaping, [](auto& in, auto&) { in.axial_torque = 8e-3; }, S::kCleaningShaping, T::kNone},
      {"c&s torque again after reverse", S::kCleaningShaping, [](auto& in, auto& t) { in.axial_torque = 9e-3; t.reverses = 1; t.since_reverse = 0.5; }, S::kHrcWait, T::kHrcTorqueAgain},
      {"c&s torque after the retry window", S::kCleaningShaping, [](auto& in, auto& t) { in.axial_torque = 9e-3; t.reverses = 1; t.since_reverse = 2.5; }, S::kReverse, T::kTorqueOverLimit},
      {"c&s apex", S::kCleaningShaping, [](auto& in, auto&) { in.command = C::kApexReached; }, S::kDisengage, T::kApexReached},
      {"c&s flush", S::kCleaningShaping, [](auto& in, auto&) { in.command = C::kFlushNeeded; }, S::kDisengage, T::kFlushNeeded},
      {"c&s torque beats apex", S::kCleaningShaping, [](auto& in, auto&) { in.command = C::kApexReached; in.axial_torque = 0.01; }, S::kReverse, T::kTorqueOverLimit},
      {"c&s freeze beats apex", S::kCleaningShaping, [](auto& in, auto&) { in.command = C::kApexReached; in.verdict = SafetyVerdict::kFreeze; }, S::kFrozen, T::kFreeze},
      {"c&s HRC beats torque", S::kCleaningShaping, [](auto& in, auto&) { in.verdict = SafetyVerdict::kHrc; in.axial_torque = 0.01; }, S::kHrcWait, T::kHrcBySupervisor},
      {"c&s strings near limit", S::kCleaningShaping, [](auto& in, auto&) { in.strings_near_limit = true; }, S::kHrcWait, T::kHrcStringsNearLimit},
      {"c&s stop", S::kCleaningShaping, [](auto& in, auto&) { in.command = C::kStop; }, S::kHrcWait, T::kHrcByOperator},
      {"c&s high force stays", S::kCleaningShaping, [](auto& in, auto&) { in.axial_force = 3.0; }, S::kCleaningShaping, T::kNone},
      {"c&s at the entrance stays", S::kCleaningShaping, [](auto& in, auto&) { in.depth = 0; }, S::kCleaningShaping, T::kNone},
      // --- Reverse
      {"reverse done", S::kReverse, [](auto&, auto& t) { t.in_state = 1.0; }, S::kCleaningShaping, T::kReverseDone},
      {"reverse not yet done", S::kReverse, [](auto&, auto& t) { t.in_state = 0.99; }, S::kReverse, T::kNone},
      {"reverse torque ignored", S::kReverse, [](auto& in, auto& t) { in.axial_torque = 0.02; t.in_state = 0.5; }, S::kReverse, T::kNone},
      {"reverse apex ignored", S::kReverse, [](auto& in, auto& t) { in.command = C::kApexReached; t.in_state = 0.5; }, S::kReverse, T::kNone},
      {"reverse freeze", S::kReverse, [](auto& in, auto&) { in.verdict = SafetyVerdict::kFreeze; }, S::kFrozen, T::kFreeze},
      {"reverse HRC verdict", S::kReverse, [](auto& in, auto&) { in.verdict = SafetyVerdict::kHrc; }, S::kHrcWait, T::kHrcBySupervisor},
      {"reverse stop", S::kReverse, [](auto& in, auto&) { in.command = C::kStop; }, S::kHrcWait, T::kHrcByOperator},
      // --- Disengage
      {"disengage back at entrance", S::kDisengage, [](auto& in, auto&) { in.depth = 0.15e-3; }, S::kIdle, T::kDisengaged},
      {"disengage still inside", S::kDisengage, [](auto& in, auto&) { in.depth = 0.3e-3; }, S::kDisengage, T::kNone},
      {"disengage torque ignored", S::kDisengage, [](auto& in, auto&) { in.axial_torque = 0.02; }, S::kDisengage, T::kNone},
      {"disengage freeze", S::kDisengage, [](auto& in, auto&) { in.verdict = SafetyVerdict::kFreeze; }, S::kFrozen, T::kFreeze},
      {"disengage strings near limit", S::kDisengage, [](auto& in, auto&) { in.strings_near_limit = true; }, S::kHrcWait, T::kHrcStringsNearLimit},
      {"disengage stop", S::kDisengage, [](auto& in, auto&) { in.command = C::kStop; }, S::kHrcWait, T::kHrcByOperator},
      // --- HRC and wait
      {"hrc resume", S::kHrcWait, [](auto& in, auto&) { in.command = C::kResume; }, S::kInsertion, T::kResume},
      {"hrc resume without PTM", S::kHrcWait, [](auto& in, auto&) { in.command = C::kResume; in.ptm_ready = false; }, S::kHrcWait, T::kNone},
      {"hrc resume under HRC verdict", S::kHrcWait, [](auto& in, auto&) { in.command = C::kResume; in.verdict = SafetyVerdict::kHrc; }, S::kHrcWait, T::kNone},
      {"hrc resume with strings near limit", S::kHrcWait, [](auto& in, auto&) { in.command = C::kResume; in.strings_near_limit = true; }, S::kHrcWait, T::kNone},
      {"hrc end", S::kHrcWait, [](auto& in, auto&) { in.command = C::kEndTreatment; }, S::kIdle, T::kEndFromHrc},
      {"hrc start ignored", S::kHrcWait, [](auto& in, auto&) { in.command = C::kStart; }, S::kHrcWait, T::kNone},
      {"hrc freeze", S::kHrcWait, [](auto& in, auto&) { in.verdict = SafetyVerdict::kFreeze; }, S::kFrozen, T::kFreeze},
      {"hrc strings stay", S::kHrcWait, [](auto& in, auto&) { in.strings_near_limit = true; }, S::kHrcWait, T::kNone},
      // --- Frozen
      {"frozen acknowledged", S::kFrozen, [](auto& in, auto&) { in.command = C::kAcknowledge; }, S::kIdle, T::kAcknowledgeFreeze},
      {"frozen acknowledged while still unsafe", S::kFrozen, [](auto& in, auto&) { in.command = C::kAcknowledge; in.verdict = SafetyVerdict::kFreeze; }, S::kFrozen, T::kNone},
      {"frozen acknowledged under an HRC verdict", S::kFrozen, [](auto& in, auto&) { in.command = C::kAcknowledge; in.verdict = SafetyVerdict::kHrc; }, S::kIdle, T::kAcknowledgeFreeze},
      {"frozen end treatment is no acknowledgement", S::kFrozen, [](auto& in, auto&) { in.command = C::kEndTreatment; }, S::kFrozen, T::kNone},
      {"idle acknowledge ignored", S::kIdle, [](auto& in, auto&) { in.command = C::kAcknowledge; }, S::kIdle, T::kNone},
      {"c&s acknowledge ignored", S::kCleaningShaping, [](auto& in, auto&) { in.command = C::kAcknowledge; }, S::kCleaningShaping, T::kNone},
      {"hrc-wait acknowledge ignored", S::kHrcWait, [](auto& in, auto&) { in.command = C::kAcknowledge; }, S::kHrcWait, T::kNone},
      {"frozen apex ignored", S::kFrozen, [](auto& in, auto&) { in.command = C::kApexReached; }, S::kFrozen, T::kNone},
      {"frozen resume ignored", S::kFrozen, [](auto& in, auto&) { in.command = C::kResume; }, S::kFrozen, T::kNone},
      {"frozen start ignored", S::kFrozen, [](auto& in, auto&) { in.command = C::kStart; }, S::kFrozen, T::kNone},
      {"frozen freeze does not re-fire", S::kFrozen, [](auto& in, auto&) { in.verdict = SafetyVerdict::kFreeze; }, S::kFrozen, T::kNone},
  };
  return k;
}

}  // namespace

TEST(ProcedureStateMachine, TransitionTable) {
  const ProcedureConfig cfg;
  std::set<int> rows_fired;
  for (const Case& c : cases()) {
    ProcedureInputs in = nominal();
    ProcedureTimers t;
    c.set(in, t);
    const ProcedureStep s = step(cfg, c.from, in, t);
    EXPECT_EQ(s.next, c.to) << c.name << ": got " << toString(s.next);
    EXPECT_EQ(s.transition, c.transition) << c.name << ": got " << toString(s.transition);
    EXPECT_EQ(s.record_desired_pose, c.transition == T::kStart || c.transition == T::kResume) << c.name;
    if (s.row >= 0) rows_fired.insert(s.row);
    EXPECT_EQ(s.row >= 0, c.transition != T::kNone) << c.name;
  }
  // Every row of the table is exercised by at least one case.
  for (int i = 0; i < static_cast<int>(kTransitionTable.size()); ++i) {
    EXPECT_TRUE(rows_fired.count(i) == 1) << "row " << i << " (" << toString(kTransitionTable[static_cast<std::size_t>(i)].transition)
                                          << ") never fired";
  }
}

TEST(ProcedureStateMachine, TheDefaultReverseLooksAheadAndWithoutItIsOnTheTorqueAlone) {
  // By default the predictive trigger looks 35 ms ahead: 7.9 mN*m rising at
  // 1 mN*m per ms reverses. With the horizon at 0 it stays in Cleaning &
  // Shaping, as at rest, and only the threshold reverses.
  ProcedureConfig cfg;
  EXPECT_DOUBLE_EQ(cfg.torque_prediction_horizon, 0.035);
  ProcedureInputs in = nominal();
  in.axial_torque = 7.9e-3;
  in.axial_torque_rate = 1.0;  // N*m/s
  EXPECT_TRUE(torqueOverLimit(cfg, in));
  cfg.torque_prediction_horizon = 0.0;
  EXPECT_FALSE(torqueOverLimit(cfg, in));
  EXPECT_EQ(step(cfg, S::kCleaningShaping, in, ProcedureTimers{}).transition, T::kNone);
  in.axial_torque = 8.01e-3;
  in.axial_torque_rate = -1.0;
  EXPECT_TRUE(torqueOverLimit(cfg, in));
}

TEST(ProcedureStateMachine, ThePredictiveTriggerReversesOnWhereTheTorqueIsGoing) {
  // 35 ms ahead, 11 mN*m: 6 mN*m rising at 0.15 mN*m per ms reaches
  // 6 + 0.15 * 35 = 11.25 mN*m (Reverse); at 0.14 it reaches 10.9 (not yet).
  ProcedureConfig cfg;
  cfg.torque_prediction_horizon = 0.035;
  cfg.torque_prediction_limit = 11e-3;
  ProcedureInputs in = nominal();
  in.axial_torque = 6e-3;
  in.axial_torque_rate = 0.15;
  EXPECT_TRUE(torqueOverLimit(cfg, in));
  ProcedureStep s = step(cfg, S::kCleaningShaping, in, ProcedureTimers{});
  EXPECT_EQ(s.next, S::kReverse);
  EXPECT_EQ(s.transition, T::kTorqueOverLimit);
  in.axial_torque_rate = 0.14;
  EXPECT_FALSE(torqueOverLimit(cfg, in));
  EXPECT_EQ(step(cfg, S::kCleaningShaping, in, ProcedureTimers{}).transition, T::kNone);
  // A falling torque predicts nothing; the threshold still holds.
  in.axial_torque = 7.9e-3;
  in.axial_torque_rate = -5.0;
  EXPECT_FALSE(torqueOverLimit(cfg, in));
  in.axial_torque = 8.01e-3;
  EXPECT_TRUE(torqueOverLimit(cfg, in));
  // Right after a Reverse the same prediction goes to HRC and wait.
  in.axial_torque = 6e-3;
  in.axial_torque_rate = 0.15;
  ProcedureTimers t;
  t.reverses = 1;
  t.since_reverse = 0.5;
  s = step(cfg, S::kCleaningShaping, in, t);
  EXPECT_EQ(s.next, S::kHrcWait);
  EXPECT_EQ(s.transition, T::kHrcTorqueAgain);
  // Only Cleaning & Shaping looks at it.
  EXPECT_EQ(step(cfg, S::kInsertion, in, ProcedureTimers{}).transition, T::kNone);
}

TEST(ProcedureStateMachine, NominalInputsChangeNoState) {
  // With nothing asked and nothing wrong, only Reverse (its timer) moves.
  const ProcedureConfig cfg;
  for (int k = 0; k < kProcedureStateCount; ++k) {
    const S s = static_cast<S>(k);
    const ProcedureStep st = step(cfg, s, nominal(), ProcedureTimers{});
    EXPECT_EQ(st.next, s) << toString(s);
  }
}

TEST(ProcedureStateMachine, ForceStepsUpAfterEachQuietInterval) {
  const ProcedureConfig cfg;
  ProcedureInputs in = nominal();
  ProcedureTimers t;
  const double dt = 0.05;
  std::vector<double> force_at_s;
  for (int k = 1; k <= static_cast<int>(70.0 / dt); ++k) {
    const ProcedureStep s = step(cfg, S::kCleaningShaping, in, t);
    ASSERT_EQ(s.transition, T::kNone);
    t = advanceTimers(cfg, S::kCleaningShaping, s, in, dt, t);
    if (k % 20 == 0) force_at_s.push_back(procedureOutputs(cfg, S::kCleaningShaping, t).desired_force);
  }
  // 0.4 N for the first 15 s, then 0.6, 0.8 and 1.0 N from 45 s on.
  EXPECT_DOUBLE_EQ(force_at_s[13], 0.4);  // t = 14 s
  EXPECT_DOUBLE_EQ(force_at_s[15], 0.6);  // t = 16 s
  EXPECT_DOUBLE_EQ(force_at_s[31], 0.8);  // t = 32 s
  EXPECT_DOUBLE_EQ(force_at_s[46], 1.0);  // t = 47 s
  EXPECT_DOUBLE_EQ(force_at_s.back(), 1.0);
  // A torque at the limit restarts the quiet interval.
  ProcedureTimers u;
  u.low_torque = 14.0;
  in.axial_torque = 8e-3;
  u = advanceTimers(cfg, S::kCleaningShaping, step(cfg, S::kCleaningShaping, in, u), in, dt, u);
  EXPECT_EQ(u.low_torque, 0.0);
  EXPECT_EQ(u.force_step, 0);
}

TEST(ProcedureStateMachine, OutputsPerState) {
  const ProcedureConfig cfg;
  ProcedureTimers t;
  t.force_step = 2;
  struct Want {
    S s;
    ControlMode mode;
    double force, rpm;
    bool pd;
  };
  const Want want[] = {{S::kIdle, ControlMode::kHrc, 0.0, 0.0, false},
                       {S::kInsertion, ControlMode::kAutomatic, 0.4, 0.0, true},
                       {S::kCleaningShaping, ControlMode::kAutomatic, 0.8, 150.0, true},
                       {S::kReverse, ControlMode::kAutomatic, 0.0, -250.0, true},
                       {S::kDisengage, ControlMode::kAutomatic, -0.8, -250.0, true},
                       {S::kHrcWait, ControlMode::kHrc, 0.0, 0.0, false},
                       {S::kFrozen, ControlMode::kHalted, 0.0, 0.0, false}};
  for (const Want& w : want) {
    const ProcedureOutputs o = procedureOutputs(cfg, w.s, t);
    EXPECT_EQ(o.mode, w.mode) << toString(w.s);
    EXPECT_DOUBLE_EQ(o.desired_force, w.force) << toString(w.s);
    EXPECT_DOUBLE_EQ(o.spin_rpm, w.rpm) << toString(w.s);
    EXPECT_EQ(o.pd_loop, w.pd) << toString(w.s);
    EXPECT_EQ(o.flexibility_compensator, w.pd) << toString(w.s);
  }
}

TEST(ProcedureStateMachine, AWholeRoundThenTheNextRoundStopsAtThePreviousDepth) {
  const ProcedureConfig cfg;
  S state = S::kIdle;
  ProcedureTimers t;
  std::vector<T> seen;
  auto tick = [&](ProcedureInputs in, double dt = 0.05) {
    const ProcedureStep s = step(cfg, state, in, t);
    t = advanceTimers(cfg, state, s, in, dt, t);
    if (s.transition != T::kNone) seen.push_back(s.transition);
    state = s.next;
  };
  ProcedureInputs in = nominal();
  in.depth = 0;
  in.command = C::kStart;
  tick(in);
  in.command = C::kNone;
  for (double d = 0; d < 2e-3; d += 0.1e-3) {  // insertion down to first contact
    in.depth = d;
    tick(in);
  }
  in.axial_force = 0.4;
  tick(in);
  in.axial_force = 0.4;
  for (int k = 0; k < 40; ++k) {  // shaping down to 6 mm
    in.depth = 2e-3 + k * 0.1e-3;
    tick(in);
  }
  in.axial_torque = 0.01;  // binding: reverse, 1 s, back
  tick(in);
  in.axial_torque = 1e-3;
  for (int k = 0; k < 21; ++k) tick(in);
  in.command = C::kApexReached;
  tick(in);
  in.command = C::kNone;
  for (double d = 6e-3; d > 0; d -= 0.5e-3) {
    in.depth = d;
    tick(in);
  }
  in.depth = 0;
  tick(in);
  const std::vector<T> want = {T::kStart, T::kContactForce, T::kTorqueOverLimit, T::kReverseDone,
                               T::kApexReached, T::kDisengaged};
  EXPECT_EQ(seen, want);
  EXPECT_EQ(state, S::kIdle);
  EXPECT_NEAR(t.previous_depth, 6e-3, 1e-9);  // the deepest point seen, on the way out
  // Next round with a larger file: no contact force until the old depth.
  seen.clear();
  in = nominal();
  in.depth = 0;
  in.command = C::kStart;
  tick(in);
  in.command = C::kNone;
  in.axial_force = 0.0;
  for (double d = 0; d < 6e-3 && state == S::kInsertion; d += 0.1e-3) {
    in.depth = d;
    tick(in);
  }
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[1], T::kPreviousDepth);
  EXPECT_GE(in.depth, 5.7e-3 - 1e-9);
}
