// The start-up gravity identification as the controller runs it: through
// the real Meca500 and ATI drivers against the simulated arm and sensor
// board (which carry their own handpiece mass, centroid and a 2 degree
// mounting error); the identified values are checked against the plant's.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dentibot/drivers/ati_netcan_driver.h"
#include "dentibot/drivers/meca500_driver.h"
#include "dentibot/control/ptm.h"
#include "dentibot/control/system_geometry.h"
#include "dentibot/firmware/gravity_identification.h"
#include "dentibot/sim/plant.h"

using namespace dentibot;
using namespace dentibot::control;

namespace {

struct Rig {
  sim::PlantConfig pc;
  sim::Plant* plant = nullptr;
  Rig(double mass, double mount_error_deg, bool noise) {
    pc.arm.model = sim::perturbedArmModel(meca500R3Nominal(), 3, 0.3e-3, degToRad(0.3));
    pc.q0 << 0.0, degToRad(15.0), degToRad(25.0), 0.0, degToRad(50.0), 0.0;
    pc.meca.start_activated_and_homed = true;
    pc.motion = sim::PatientMotionKind::kStatic;
    pc.T_B_A_start = ptmNominalPose();
    pc.handpiece_mass = mass;
    pc.mount_angle_error = degToRad(mount_error_deg);
    if (noise) {
      pc.ati.force_noise = 0.003;
      pc.ati.torque_noise = 0.06e-3;
      pc.ati.gauge_bias = {180, -240, 95, -60, 310, -150};
    }
  }
};

struct Outcome {
  firmware::GravityRoutineStatus status = firmware::GravityRoutineStatus::kRunning;
  control::GravityIdentification id;
  double mass = 0;
  int poses = 0;
  const char* failure = "";
  double max_return_error = 0;  // rad
};

// Both drivers brought up on the plant, then the routine once per 10 ms tick.
Outcome runRoutine(sim::Plant& plant, double known_mass) {
  sim::SimulatedClock clock(plant);
  drivers::Meca500DriverConfig mc;
  mc.monitoring_interval_s = 0.01;
  mc.stale_after_ns = 30'000'000;
  drivers::Meca500Driver arm(plant.armChannelHostSide(), clock, mc);
  drivers::AtiNetCanDriver ati(plant.canHostSide(), clock, drivers::AtiDriverConfig{});
  firmware::GravityRoutineConfig gc;
  gc.known_mass_kg = known_mass;
  firmware::GravityIdentificationRoutine routine(arm, ati, meca500R3Nominal(), nominalSystemGeometry().T_R_S.R, gc);
  hal::JointSample js;
  hal::WrenchSample ws;
  for (int k = 0; k < 300; ++k) {
    clock.sleepUntil(clock.now() + 10'000'000);
    (void)arm.readJoints(js);
    (void)ati.read(ws);
    (void)ati.requestSample();
  }
  EXPECT_EQ(arm.state(), drivers::Meca500State::kRun);
  EXPECT_EQ(ati.state(), drivers::AtiNetCanDriver::State::kRun);
  Outcome o;
  for (int k = 0; k < 20000 && o.status == firmware::GravityRoutineStatus::kRunning; ++k) {
    clock.sleepUntil(clock.now() + 10'000'000);
    o.status = routine.step();
  }
  o.id = routine.result();
  o.mass = routine.identifiedMassKg();
  o.poses = routine.posesDone();
  o.failure = routine.failure();
  o.max_return_error = (plant.arm().q() - plant.config().q0).cwiseAbs().maxCoeff();
  return o;
}

}  // namespace

TEST(GravityRoutine, IdentifiesTheHandpieceThroughTheDriversAndReturnsToTheStartPose) {
  Rig rig(0.40, 2.0, true);
  sim::Plant plant(rig.pc);
  const Outcome o = runRoutine(plant, 0.40);
  ASSERT_EQ(o.status, firmware::GravityRoutineStatus::kDone) << o.failure;
  EXPECT_EQ(o.poses, firmware::GravityRoutineConfig::kPoses);
  EXPECT_NEAR(o.mass, 0.40, 0.005);
  EXPECT_NEAR(radToDeg(o.id.params.mount_angle), 2.0, 0.5);
  EXPECT_LT((o.id.params.centroid_S - rig.pc.handpiece_centroid_S).norm(), 2e-3);
  EXPECT_LT(o.max_return_error, 0.01);
}

TEST(GravityRoutine, AWeightThatDisagreesWithTheKnownMassFailsTheStartUp) {
  // The sensor reads a 0.25 kg handpiece where 0.40 kg is mounted: the
  // signature of a wrong scaling (a wrong calibration index on the board).
  Rig rig(0.25, 0.0, false);
  sim::Plant plant(rig.pc);
  const Outcome o = runRoutine(plant, 0.40);
  EXPECT_EQ(o.status, firmware::GravityRoutineStatus::kFailed);
  EXPECT_NE(std::string(o.failure).find("known mass"), std::string::npos) << o.failure;
  EXPECT_NEAR(o.mass, 0.25, 0.005);
}
