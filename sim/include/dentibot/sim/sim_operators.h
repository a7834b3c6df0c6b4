// The handpiece motor and the dentist of a simulated procedure, behind the
// HAL seams the controller uses on the robot:
// - SimHandpiece (hal::HandpieceMotor): a drive that is always enabled
//   (CiA 402 operation enabled) and turns the plant's file at the commanded
//   speed through the plant's speed lag;
// - SimDentist (hal::OperatorInput): presses start once the devices have
//   settled, signals "apex reached" when the true tip is within a margin of
//   the working length (the canal length), and ends the treatment when the
//   round is over; in HrcWait it resumes after a reaction time (a bounded
//   number of times), and it may irrigate at intervals (flush needed, then
//   the same file again). It watches the controller's procedure state, as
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
  double hrc_since_ = -1.0;
  int resumes_ = 0, resumes_total_ = 0;  // in this round, in all
  double shaping_time_ = 0.0, last_poll_ = -1.0;  // s of Cleaning & Shaping since the last start
  bool flush_pending_ = false;  // flush signalled: the next Idle is an irrigation, not the round's end
  int flushes_ = 0;
};

}  // namespace dentibot::sim
