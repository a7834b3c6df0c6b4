// The simulated dentist's troubleshooting in HrcWait: resume after the
// reaction time, again after another one while the state stays, at most
// max_resumes times, then the end of the treatment.
#include <gtest/gtest.h>

#include <vector>

#include "dentibot/firmware/sim_rig.h"
#include "dentibot/sim/canal_model.h"
#include "dentibot/sim/plant.h"
#include "dentibot/sim/sim_operators.h"

using namespace dentibot;

TEST(SimDentist, ResumesFromHrcWaitAfterItsReactionTimeABoundedNumberOfTimes) {
  sim::PlantConfig pc;
  pc.motion = sim::PatientMotionKind::kStatic;
  sim::Plant plant(pc);
  sim::SimulatedClock clock(plant);
  fsm::ProcedureState state = fsm::ProcedureState::kIdle;
  sim::DentistScript script;
  script.start_at = 0.5;
  script.hrc_reaction = 1.0;
  script.max_resumes = 2;
  sim::SimDentist dentist(plant, clock, state, script);
  struct Event {
    double t;
    hal::OperatorEvent e;
  };
  std::vector<Event> events;
  for (int k = 1; k <= 600; ++k) {  // 6 s at 100 Hz
    clock.sleepUntil(static_cast<hal::TimeNs>(k) * 10'000'000);
    const double t = k * 0.01;
    if (t >= 1.0 - 1e-9 && t < 1.01) state = fsm::ProcedureState::kHrcWait;  // the override at 1 s
    hal::OperatorInputSample s;
    if (dentist.poll(s) && s.event != hal::OperatorEvent::kNone) events.push_back({t, s.event});
  }
  ASSERT_EQ(events.size(), 4u);
  EXPECT_EQ(events[0].e, hal::OperatorEvent::kStart);
  EXPECT_NEAR(events[0].t, 0.5, 1e-9);
  // The state stays HrcWait (the resume is refused): pressed again each reaction time.
  EXPECT_EQ(events[1].e, hal::OperatorEvent::kResume);
  EXPECT_NEAR(events[1].t, 2.0, 0.011);
  EXPECT_EQ(events[2].e, hal::OperatorEvent::kResume);
  EXPECT_NEAR(events[2].t, 3.0, 0.011);
  EXPECT_EQ(events[3].e, hal::OperatorEvent::kEndTreatment);
  EXPECT_NEAR(events[3].t, 4.0, 0.011);
  EXPECT_EQ(dentist.resumes(), 2);
  EXPECT_NEAR(dentist.endedAt(), 4.0, 0.011);
}

// "Apex reached" that the controller did not act on (it came in the tick
// the state machine reversed, which takes precedence): the dentist, still
// seeing Cleaning & Shaping, presses it again after the reaction time, and
// stops pressing once the controller disengages; the round counts once.
TEST(SimDentist, PressesApexAgainWhileTheControllerGoesOnShaping) {
  firmware::SimRunConfig cfg;
  cfg.procedure = true;
  cfg.scenario = firmware::Scenario::kStatic;
  cfg.canal = sim::findCanalModel("A1");
  cfg.insertion_depth = 10.5e-3;  // beyond the working length (10.26 mm)
  cfg.dentist.hrc_reaction = 1.0;
  firmware::SimRig rig(cfg);
  std::vector<double> apex;
  for (int k = 1; k <= 500; ++k) {  // 5 s at 100 Hz
    rig.clock.sleepUntil(static_cast<hal::TimeNs>(k) * 10'000'000);
    const double t = k * 0.01;
    // Shaping from 0.6 s; the controller disengages at 3.5 s.
    rig.observed_state = t < 0.6 ? fsm::ProcedureState::kIdle
                         : t < 3.5 ? fsm::ProcedureState::kCleaningShaping
                                   : fsm::ProcedureState::kDisengage;
    hal::OperatorInputSample s;
    if (rig.dentist.poll(s) && s.event == hal::OperatorEvent::kApexReached) apex.push_back(t);
  }
  ASSERT_EQ(apex.size(), 3u);
  EXPECT_NEAR(apex[0], 0.6, 0.011);
  EXPECT_NEAR(apex[1], 1.6, 0.011);
  EXPECT_NEAR(apex[2], 2.6, 0.011);
  EXPECT_EQ(rig.dentist.apexSignals(), 1);
}
