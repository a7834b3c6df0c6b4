// The handpiece motor and the dentist of a simulated procedure, behind the
// HAL seams the controller uses on the robot:
// - SimHandpiece (hal::HandpieceMotor): a drive that is always enabled
//   (CiA 402 operation enabled) and turns the plant's file at the commanded
//   speed through the plant's speed lag;
// - SimDentist (hal::OperatorInput): presses start once the devices have
//   settled, signals "apex reached" when the true tip is within a margin of
//   the working length (the canal length; for SX, which shapes the coronal
//   part only, two thirds of it) — again after its reaction time while the
//   controller goes on shaping —, and ends the treatment when the
//   round is over; in HrcWait it resumes after a reaction time (a bounded
//   number of times), and it may irrigate at intervals (flush needed, then
//   the same file again). In the HRC states its hand holds the handpiece
//   steady against the tooth (HRC: the dentist moves the arm). It watches the controller's procedure state, as
//   the dentist watches the GUI.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/fsm/procedure_state_machine.h"
#include "dentibot/hal/handpiece_motor.h"
#include "dentibot/hal/operator_input.h"
#include "dentibot/sim/plant.h"

namespace dentibot::sim {

class SimHandpiece final : public hal::HandpieceMotor {
 public:
  SimHandpiece(Plant& plant, const hal::Clock& clock) : plant_(plant), clock_(clock) {}
  bool command(const hal::HandpieceCommand& cmd) override;
  bool read(hal::HandpieceState& state) override;

 private:
  Plant& plant_;
  const hal::Clock& clock_;
  std::uint32_t sequence_ = 0;
};

struct DentistScript {
  double start_at = 0.5;             // s: handpiece positioned, PTM connected
  double apex_margin = 0.5e-3;       // m short of the canal length: "apex reached"
  // The auxiliary shaper SX works the coronal part only: its round ends
  // ("apex reached", the file's working length) at this fraction of the
  // canal length.
  double auxiliary_fraction = 2.0 / 3.0;
  double end_after_idle = 0.5;       // s in Idle after the round before ending the treatment
  // Rounds with these files in turn (none: one round with the plant's file):
  // after each round back in Idle the dentist changes the file, and starts
  // again after change_time.
  std::array<const FileSize*, 6> files{};
  int file_count = 0;
  double change_time = 2.0;          // s
  // Troubleshooting in HrcWait: the dentist presses resume after this
  // reaction time, at most max_resumes times in a round; after that the
  // treatment is ended from HrcWait.
  double hrc_reaction = 1.0;         // s
  int max_resumes = 3;
  // Irrigation: after this many seconds of Cleaning & Shaping in a round the
  // dentist signals "flush needed"; back in Idle the canal is irrigated for
  // flush_time and the same file starts again (the insertion then goes back
  // to the previous round's depth). 0: never.
  double flush_every = 0.0;          // s
  double flush_time = 2.0;           // s
  // The hand: in the HRC states (Idle once started, HrcWait) the dentist
  // holds the handpiece where it is against the tooth — the finger rest on
  // the jaw moves the hand with the patient — and in HrcWait first draws the
  // file back by hrc_relief along its axis. A spring-damper on the file's
  // pose in the tooth frame, limited to what a hand does gently; the
  // controller's admittance turns it into the arm's motion.
  bool hold_in_hrc = true;
  double hand_stiffness = 300.0;     // N/m
  double hand_damping = 5.0;         // N*s/m
  double hand_rot_stiffness = 0.2;   // N*m/rad, about x and y of {F} (the file's spin is free)
  double hand_max_force = 3.0;       // N
  double hand_max_torque = 0.05;     // N*m
  double hrc_relief = 0.5e-3;        // m
};

class SimDentist final : public hal::OperatorInput {
 public:
  SimDentist(Plant& plant, const hal::Clock& clock, const fsm::ProcedureState& state,
             const DentistScript& script = {});
  bool poll(hal::OperatorInputSample& sample) override;
  // The treatment was ended at endedAt() (s), -1 before.
  double endedAt() const { return ended_at_; }
  int roundsStarted() const { return round_ + (started_ ? 1 : 0); }
  int apexSignals() const { return apex_signals_; }
  // The hand, once per tick before the controller runs: sets the plant's
  // hand wrench (zero outside the HRC states).
  void guide();
  int resumes() const { return resumes_total_; }
  int flushes() const { return flushes_; }

 private:
  double ended_at_ = -1.0;
  Plant& plant_;
  const hal::Clock& clock_;
  const fsm::ProcedureState& state_;
  DentistScript script_;
  bool started_ = false, apex_signalled_ = false, ended_ = false, left_idle_ = false;
  double idle_since_ = -1.0;
  double next_start_ = 0.0;
  int round_ = 0;  // rounds finished
  int apex_signals_ = 0;
  double apex_signalled_at_ = -1.0;  // s, the last "apex reached" press of this round
  double hrc_since_ = -1.0;
  int resumes_ = 0, resumes_total_ = 0;  // in this round, in all
  double shaping_time_ = 0.0, last_poll_ = -1.0;  // s of Cleaning & Shaping since the last start
  bool flush_pending_ = false;  // flush signalled: the next Idle is an irrigation, not the round's end
  int flushes_ = 0;
  bool holding_ = false;
  fsm::ProcedureState held_in_ = fsm::ProcedureState::kIdle;
  control::Transform hold_T_P_F_;  // where the hand keeps the file, in the tooth frame
  control::Vec3 last_error_F_ = control::Vec3::Zero();
  double last_guide_t_ = -1.0;
};

}  // namespace dentibot::sim
