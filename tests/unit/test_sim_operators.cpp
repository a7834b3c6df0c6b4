// The simulated dentist's troubleshooting in HrcWait: resume after the
// reaction time, again after another one while the state stays, at most
// max_resumes times, then the end of the treatment. The plant's canal
// obstruction and its S2 peaks taken at every plant step.
#include <gtest/gtest.h>

#include <cmath>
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

namespace {
// The plant's rig for the F1 file `depth` deep in A1, the patient still.
firmware::SimRunConfig f1InA1(double depth) {
  firmware::SimRunConfig cfg;
  cfg.scenario = firmware::Scenario::kStatic;
  cfg.canal = sim::findCanalModel("A1");
  cfg.file_size = sim::findFileSize("F1");
  cfg.insertion_depth = depth;
  return cfg;
}
constexpr double kCuttingSpeed = 150.0 * 2.0 * 3.14159265358979 / 60.0;  // rad/s
}  // namespace

TEST(Plant, TheObstructionRampsPerStepAndTheS2PeaksAreTakenAtEveryStep) {
  // F1 7 mm deep in A1, the patient still, the file turning forward at
  // 150 rpm: an obstruction at 0.3 N*m/s adds 0.3 mN*m per 1 ms step. The
  // peaks equal the largest |torque| and push over the steps, read here
  // from the contact after each single step; stopping the file releases it
  // with the torque it had reached.
  sim::Plant plant(firmware::plantConfigFor(f1InA1(7e-3)));
  plant.setFileSpeed(kCuttingSpeed);
  const hal::TimeNs step = 1'000'000;
  hal::TimeNs t = step;
  plant.advanceTo(t);
  plant.addObstruction(0.3, 30e-3);
  double peak_torque = 0.0, peak_push = 0.0;
  for (int k = 0; k < 30; ++k) {
    t += step;
    plant.advanceTo(t);
    peak_torque = std::fmax(peak_torque, std::fabs(plant.contact().wrench_F.tau.z()));
    peak_push = std::fmax(peak_push, -plant.contact().wrench_F.f.z());
  }
  EXPECT_NEAR(plant.obstructionOnset(), 0.002, 1e-12);
  EXPECT_GE(plant.obstructionBaseTorque(), 0.0);
  EXPECT_GE(plant.peakAxialTorque(), peak_torque);  // and the steps before the obstruction
  EXPECT_NEAR(plant.peakAxialTorque(), peak_torque, 1e-12);
  EXPECT_GE(plant.peakApicalForce(), peak_push);
  EXPECT_GT(peak_torque, 9e-3);  // 30 steps of 0.3 mN*m on the cutting torque
  EXPECT_LT(plant.obstructionReleased(), 0.0);
  plant.setFileSpeed(0.0);
  t += step;
  plant.advanceTo(t);
  EXPECT_NEAR(plant.obstructionReleased(), 0.032, 1e-12);  // the step after the last of the 30
  EXPECT_NEAR(plant.obstructionTorqueAtRelease(), 30 * 0.3e-3, 1e-12);
}

TEST(Plant, AnArmedFractureBreaksTheFileAtItsNextForwardCutOverTheLoad) {
  // F1 8 mm deep in A1 is held by the wall; standing still it does not
  // break however long it is armed; turning, it breaks at the first step
  // whose cutting torque passes the load (1 mN*m), and from then the
  // handpiece feels nothing of the canal.
  sim::Plant plant(firmware::plantConfigFor(f1InA1(8e-3)));
  const hal::TimeNs step = 1'000'000;
  hal::TimeNs t = step;
  plant.advanceTo(t);
  plant.armFracture(1e-3);
  for (int k = 0; k < 20; ++k) plant.advanceTo(t += step);
  EXPECT_LT(plant.fractureOnset(), 0.0);
  EXPECT_FALSE(plant.shaping().fractured());
  plant.setFileSpeed(kCuttingSpeed);
  double torque_before = 0.0;
  int steps = 0;
  for (; steps < 200 && plant.fractureOnset() < 0.0; ++steps) {
    torque_before = std::fabs(plant.cutting().torque);
    plant.advanceTo(t += step);
  }
  ASSERT_GE(plant.fractureOnset(), 0.0);
  EXPECT_NEAR(plant.fractureOnset(), 0.021 + 0.001 * steps, 1e-9);
  EXPECT_TRUE(plant.shaping().fractured());
  EXPECT_LE(torque_before, 1e-3);  // the step before, still under the load
  for (int k = 0; k < 5; ++k) {
    plant.advanceTo(t += step);
    EXPECT_EQ(plant.contact().wrench_F.vector().norm(), 0.0) << k;
  }
}
