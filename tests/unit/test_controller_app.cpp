// The controller's tick against hand-made devices behind the HAL, the
// executive on a clock moved by hand: the FREEZE latch and the dentist's
// acknowledgement, commands judged before they are sent, refused commands
// and future-stamped samples reaching the supervisor.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <limits>

#include "dentibot/control/ptm.h"
#include "dentibot/firmware/controller_app.h"
#include "dentibot/firmware/executive.h"
#include "dentibot/firmware/telemetry_ring.h"
#include "manual_clock.h"

using namespace dentibot;
using namespace dentibot::control;
using firmware::Verdict;
using fsm::ProcedureState;
using fsm::SafetyReason;

namespace {

struct FakeArm final : hal::ArmPort {
  const hal::Clock& clock;
  JointVector q;
  bool accept = true;
  bool nan = false;
  bool implausible = false;  // the driver refused a record: health kInvalid
  int commands = 0, stops = 0, non_finite_commands = 0;
  std::array<double, 6> last{};
  explicit FakeArm(const hal::Clock& c) : clock(c) {
    q << 0.0, degToRad(15.0), degToRad(25.0), 0.0, degToRad(50.0), 0.0;
  }
  bool readJoints(hal::JointSample& s) override {
    for (int i = 0; i < 6; ++i) s.q_rad[static_cast<std::size_t>(i)] = nan && i == 0 ? std::nan("") : q[i];
    s.health.status = implausible ? hal::DeviceStatus::kInvalid : hal::DeviceStatus::kOk;
    s.health.stamp_ns = clock.now();
    ++s.health.sequence;
    return true;
  }
  bool commandJointVelocity(const std::array<double, 6>& v) override {
    ++commands;
    for (double x : v)
      if (!std::isfinite(x)) ++non_finite_commands;
    last = v;
    return accept;
  }
  bool stop() override {
    ++stops;
    last = {};
    return true;
  }
};

struct FakePots final : hal::StringPots {
  const hal::Clock& clock;
  StringLengths l;
  explicit FakePots(const hal::Clock& c) : clock(c) {
    const PtmSolver ptm(ptmPublishedGeometry(), ptmPublishedStroke(), PtmSolverConfig{});
    l = ptm.inverseKinematics(ptmNominalPose());
  }
  bool read(hal::StringLengthSample& s) override {
    for (int i = 0; i < 6; ++i) s.length_m[static_cast<std::size_t>(i)] = l[i];
    s.health.status = hal::DeviceStatus::kOk;
    s.health.stamp_ns = clock.now();
    return true;
  }
};

struct FakeWrench final : hal::WrenchSensor {
  const hal::Clock& clock;
  bool silent = false;
  hal::TimeNs stamp_offset = 0;  // stamps in the controller's future when > 0
  std::array<double, 3> force_S{};   // N, in {S}
  std::array<double, 3> torque_S{};  // N*m, in {S}
  explicit FakeWrench(const hal::Clock& c) : clock(c) {}
  bool read(hal::WrenchSample& s) override {
    if (silent) {
      s.health.status = hal::DeviceStatus::kNoData;
      return false;
    }
    s.force_S = force_S;
    s.torque_S = torque_S;
    s.health.status = hal::DeviceStatus::kOk;
    s.health.stamp_ns = clock.now() + stamp_offset;
    return true;
  }
  bool requestSample() override { return true; }
};

struct FakeHandpiece final : hal::HandpieceMotor {
  bool accept = true;
  hal::HandpieceCommand last;
  int commands = 0;
  bool command(const hal::HandpieceCommand& c) override {
    last = c;
    ++commands;
    return accept;
  }
  bool read(hal::HandpieceState&) override { return true; }
};

struct FakeInput final : hal::OperatorInput {
  std::deque<hal::OperatorEvent> events;
  bool lost = false;
  bool poll(hal::OperatorInputSample& s) override {
    s.event = hal::OperatorEvent::kNone;
    if (!events.empty()) {
      s.event = events.front();
      events.pop_front();
    }
    s.health.status = lost ? hal::DeviceStatus::kTransportError : hal::DeviceStatus::kOk;
    return !lost;
  }
};

// The black box's loss counter, as the controller reads it.
struct FakeRecorder final : hal::TelemetrySink {
  std::uint64_t lost = 0;
  bool push(const void*, std::size_t) override { return true; }
  std::uint64_t dropped() const override { return lost; }
};

struct Bench {
  test_support::ManualClock clock;
  FakeArm arm{clock};
  FakePots pots{clock};
  FakeWrench wrench{clock};
  FakeHandpiece handpiece;
  FakeInput input;
  FakeRecorder recorder;
  firmware::SpscRing<firmware::ControllerRecord, 1024> ring;
  firmware::ControllerConfig cfg;
  firmware::ControllerApp* app = nullptr;
  alignas(firmware::ControllerApp) unsigned char app_storage[sizeof(firmware::ControllerApp)];
  firmware::ExecutiveConfig ec;
  firmware::CyclicExecutive executive{clock, ec};
  firmware::ControllerRecord last;

  explicit Bench(bool procedure = true, void (*configure)(firmware::ControllerConfig&) = nullptr) {
    cfg.run_procedure = procedure;
    if (configure != nullptr) configure(cfg);
    cfg.gravity.R_R_S_nominal = cfg.geometry.T_R_S.R;
    firmware::ControllerDevices dev{arm, pots, wrench, ring, &handpiece, &input, &recorder};
    app = new (app_storage) firmware::ControllerApp(dev, cfg);
  }
  ~Bench() { app->~ControllerApp(); }
  void run(int ticks) {
    for (int i = 0; i < ticks; ++i) {
      executive.run(*app, 1);
      while (ring.pop(last)) {
      }
    }
  }
};

}  // namespace

TEST(ControllerApp, AFreezeHoldsUntilTheDentistAcknowledgesWithTheCauseCleared) {
  Bench b;
  b.run(50);
  ASSERT_EQ(b.last.verdict, Verdict::kOk) << toString(b.last.reason);
  EXPECT_EQ(b.last.state, ProcedureState::kIdle);
  EXPECT_GT(b.arm.commands, 0);  // HRC: the admittance moves the arm

  b.wrench.silent = true;  // the force sensor stops answering
  b.run(5);
  EXPECT_EQ(b.last.verdict, Verdict::kFreeze);
  EXPECT_EQ(b.last.reason, SafetyReason::kStaleWrench);
  EXPECT_EQ(b.last.state, ProcedureState::kFrozen);
  const int commands_at_freeze = b.arm.commands;

  b.input.events.push_back(hal::OperatorEvent::kAcknowledge);  // too early: the sensor is still silent
  b.run(5);
  EXPECT_EQ(b.last.verdict, Verdict::kFreeze);
  EXPECT_EQ(b.last.state, ProcedureState::kFrozen);

  b.wrench.silent = false;  // the cause clears, but nobody acknowledged
  b.run(20);
  EXPECT_EQ(b.last.verdict, Verdict::kFreeze);
  EXPECT_EQ(b.last.reason, SafetyReason::kStaleWrench);  // the first cause is kept
  EXPECT_EQ(b.last.state, ProcedureState::kFrozen);
  EXPECT_EQ(b.arm.commands, commands_at_freeze);  // no motion command while frozen
  EXPECT_EQ(b.handpiece.last.direction, hal::SpinDirection::kStopped);

  b.input.events.push_back(hal::OperatorEvent::kEndTreatment);  // not an acknowledgement
  b.run(2);
  EXPECT_EQ(b.last.state, ProcedureState::kFrozen);

  b.input.events.push_back(hal::OperatorEvent::kAcknowledge);
  b.run(1);
  EXPECT_EQ(b.last.verdict, Verdict::kOk);
  EXPECT_EQ(b.last.state, ProcedureState::kIdle);
  EXPECT_EQ(b.last.transition, fsm::Transition::kAcknowledgeFreeze);
  b.run(10);
  EXPECT_GT(b.arm.commands, commands_at_freeze);  // hand-guided again
  EXPECT_EQ(b.handpiece.last.direction, hal::SpinDirection::kStopped);
  EXPECT_EQ(b.last.verdict, Verdict::kOk);
}

TEST(ControllerApp, ARefusedArmCommandFreezesTheNextTick) {
  Bench b;
  b.run(30);
  ASSERT_EQ(b.last.verdict, Verdict::kOk);
  b.arm.accept = false;
  b.run(1);
  EXPECT_EQ(b.app->commandFailures(), 1U);
  b.run(1);
  EXPECT_EQ(b.last.verdict, Verdict::kFreeze);
  EXPECT_EQ(b.last.reason, SafetyReason::kCommandRefused);
}

TEST(ControllerApp, ARefusedHandpieceCommandFreezes) {
  Bench b;
  b.run(30);
  b.handpiece.accept = false;
  b.run(2);
  EXPECT_EQ(b.last.verdict, Verdict::kFreeze);
  EXPECT_EQ(b.last.reason, SafetyReason::kCommandRefused);
}

TEST(ControllerApp, ASampleStampedInTheFutureIsAFaultNotFreshForEver) {
  Bench b;
  b.run(30);
  ASSERT_EQ(b.last.verdict, Verdict::kOk);
  b.wrench.stamp_offset = 1'000'000'000;  // one frame stamped 1 s ahead
  b.run(1);
  b.wrench.stamp_offset = 0;
  b.wrench.silent = true;  // and then nothing more
  b.run(1);
  EXPECT_EQ(b.last.verdict, Verdict::kFreeze);
  EXPECT_EQ(b.last.reason, SafetyReason::kWrenchDevice);
}

TEST(ControllerApp, ANonFiniteCommandIsNeverSent) {
  Bench b;
  b.run(30);
  ASSERT_EQ(b.last.verdict, Verdict::kOk);
  b.arm.nan = true;
  b.run(5);
  EXPECT_EQ(b.last.verdict, Verdict::kFreeze);
  EXPECT_EQ(b.arm.non_finite_commands, 0);
}

TEST(ControllerApp, AnImplausibleJointRecordFreezes) {
  // One record refused by the arm's driver (30 degrees off, too fast): the
  // supervisor freezes on the same tick instead of tracking through it.
  Bench b;
  b.run(30);
  ASSERT_EQ(b.last.verdict, Verdict::kOk);
  b.arm.implausible = true;
  b.run(1);
  EXPECT_EQ(b.last.verdict, Verdict::kFreeze);
  EXPECT_EQ(b.last.reason, SafetyReason::kArmError);
}

TEST(ControllerApp, ARecordLostByTheBlackBoxEndsTheAutomation) {
  Bench b;
  b.run(30);
  b.input.events.push_back(hal::OperatorEvent::kStart);
  b.run(3);
  ASSERT_EQ(b.last.state, ProcedureState::kInsertion);
  ASSERT_EQ(b.last.verdict, Verdict::kOk);
  b.recorder.lost = 1;  // the writer fell behind (or the disk refused) once
  b.run(1);
  EXPECT_EQ(b.last.verdict, Verdict::kHrc);
  EXPECT_EQ(b.last.reason, SafetyReason::kRecorderLoss);
  b.run(1);
  EXPECT_EQ(b.last.state, ProcedureState::kHrcWait);
  EXPECT_EQ(b.handpiece.last.direction, hal::SpinDirection::kStopped);
  b.run(100);  // the loss is for the rest of the run: no automation that is not recorded
  EXPECT_EQ(b.last.verdict, Verdict::kHrc);
  EXPECT_EQ(b.last.reason, SafetyReason::kRecorderLoss);
}

TEST(ControllerApp, ALostFootSwitchStopsTheAutomation) {
  Bench b;
  b.run(30);
  b.input.events.push_back(hal::OperatorEvent::kStart);
  b.run(3);
  ASSERT_EQ(b.last.state, ProcedureState::kInsertion);
  b.input.lost = true;  // unplugged: the dentist could not stop the file any more
  b.run(1);
  EXPECT_EQ(b.last.verdict, Verdict::kHrc);
  EXPECT_EQ(b.last.reason, SafetyReason::kOperatorInputLost);
  b.run(1);
  EXPECT_EQ(b.last.state, ProcedureState::kHrcWait);
  EXPECT_EQ(b.handpiece.last.direction, hal::SpinDirection::kStopped);
}

TEST(ControllerApp, ATorqueOverrideSetsNoStandingFileTurning) {
  // 11 mN*m about the file's axis with the file standing in Idle (the
  // dentist twisting the handpiece): HRC on the torque margin, and the
  // handpiece stays stopped: the torque relief turns back only a file that
  // was turning (ControllerApp::torqueRelief).
  Bench b;
  b.run(30);
  ASSERT_EQ(b.last.verdict, Verdict::kOk);
  ASSERT_EQ(b.handpiece.last.direction, hal::SpinDirection::kStopped);
  const Mat3 R_S_F = b.cfg.geometry.T_R_S.R.transpose() * b.cfg.geometry.T_R_F.R;
  const Vec3 tau_S = R_S_F * Vec3(0, 0, 11e-3);
  b.wrench.torque_S = {tau_S.x(), tau_S.y(), tau_S.z()};
  for (int k = 0; k < 20; ++k) {
    b.run(1);
    EXPECT_EQ(b.handpiece.last.direction, hal::SpinDirection::kStopped) << k;
    EXPECT_EQ(b.handpiece.last.speed_rpm, 0.0) << k;
  }
  EXPECT_EQ(b.last.verdict, Verdict::kHrc);
  EXPECT_EQ(b.last.reason, SafetyReason::kAxialTorqueNearLimit);
  EXPECT_FALSE(b.app->torqueRelief());
}

namespace {

// The sensor reading a contact force f_F on the file (the payload's
// gravity zero in this bench).
void pressFile(Bench& b, const Vec3& f_F) {
  const Mat3 R_F_S = (b.cfg.geometry.T_R_F.inverse() * b.cfg.geometry.T_R_S).R;
  const Vec3 f_S = R_F_S.transpose() * f_F;
  b.wrench.force_S = {f_S.x(), f_S.y(), f_S.z()};
}

// The frozen arm sends no motion for `ticks` ticks.
void expectHeldFor(Bench& b, int ticks) {
  const int commands = b.arm.commands;
  b.run(ticks);
  EXPECT_EQ(b.arm.commands, commands);
  EXPECT_EQ(b.last.qdot.norm(), 0.0);
}

}  // namespace

// A FREEZE on the apical force leaves the arm and the sensor trustworthy:
// the file yields along the load while it exceeds the threshold, at the
// rate of control/freeze_yield.h, stops below it, and a second fault (the
// sensor going silent) stops the yield.
TEST(ControllerApp, AFrozenArmYieldsToAGrowingLoadAndStopsBelowTheThreshold) {
  Bench b;
  b.run(50);
  ASSERT_EQ(b.last.verdict, Verdict::kOk) << toString(b.last.reason);
  const Vec3 load(0.6, -0.3, -4.5);  // 4.5 N pushing the file back: beyond S2
  pressFile(b, load);
  b.run(3);
  ASSERT_EQ(b.last.verdict, Verdict::kFreeze);
  ASSERT_EQ(b.last.reason, SafetyReason::kApicalForceLimit);
  EXPECT_EQ(b.last.state, ProcedureState::kFrozen);
  const Vec3 f_F = b.last.wrench_F.head<3>();
  ASSERT_NEAR((f_F - load).norm(), 0.0, 1e-9);
  // By hand: 2.4 mm/s per N over 1 N, along the load (|load| = 4.5497 N).
  const Vec3 expected = load * (2.4e-3 * (load.norm() - 1.0) / load.norm());
  EXPECT_NEAR((b.last.twist_F.head<3>() - expected).norm(), 0.0, 1e-12);
  EXPECT_EQ(b.last.twist_F.tail<3>().norm(), 0.0);
  EXPECT_GT(b.last.qdot.norm(), 0.0);
  EXPECT_GT(std::fabs(b.arm.last[2]) + std::fabs(b.arm.last[1]), 0.0);  // sent
  EXPECT_EQ(b.handpiece.last.direction, hal::SpinDirection::kStopped);

  pressFile(b, Vec3(0.0, 0.0, -0.9));  // relieved: below the threshold
  const int stops = b.arm.stops;
  b.run(2);
  EXPECT_EQ(b.last.verdict, Verdict::kFreeze);
  EXPECT_EQ(b.last.qdot.norm(), 0.0);
  EXPECT_GT(b.arm.stops, stops);

  pressFile(b, load);  // pressed again: yields again
  b.run(2);
  EXPECT_GT(b.last.qdot.norm(), 0.0);
  b.wrench.silent = true;  // a second fault: the load can no longer be trusted
  b.run(4);
  EXPECT_EQ(b.last.verdict, Verdict::kFreeze);
  EXPECT_EQ(b.last.reason, SafetyReason::kApicalForceLimit);  // the first cause is kept
  EXPECT_EQ(b.last.qdot.norm(), 0.0);
  expectHeldFor(b, 5);
}

// The same load after a FREEZE whose cause is the arm itself: held still.
TEST(ControllerApp, AFreezeOnTheArmsOwnFaultHoldsAgainstTheLoad) {
  Bench b;
  b.run(50);
  b.arm.implausible = true;  // the driver refuses a record
  b.run(2);
  ASSERT_EQ(b.last.verdict, Verdict::kFreeze);
  b.arm.implausible = false;
  pressFile(b, Vec3(0.0, 0.0, -4.5));
  expectHeldFor(b, 10);
}

// Off, the frozen arm holds against any load, as a FREEZE did before.
TEST(ControllerApp, WithTheYieldOffAFrozenArmHolds) {
  Bench b(true, [](firmware::ControllerConfig& c) { c.freeze_yield.enabled = false; });
  b.run(50);
  pressFile(b, Vec3(0.0, 0.0, -4.5));
  b.run(3);
  ASSERT_EQ(b.last.verdict, Verdict::kFreeze);
  expectHeldFor(b, 10);
}

// A passing fault (the sensor silent for a few ticks) freezes; once its
// samples are fresh again, a load on the file makes the arm yield: a halted
// file in a moving jaw is the greater hazard.
TEST(ControllerApp, AFreezeOnAPassingFaultYieldsOnceTheInputsHoldAgain) {
  Bench b;
  b.run(50);
  b.wrench.silent = true;
  b.run(4);
  ASSERT_EQ(b.last.verdict, Verdict::kFreeze);
  ASSERT_EQ(b.last.reason, SafetyReason::kStaleWrench);
  const int commands = b.arm.commands;
  pressFile(b, Vec3(0.0, 0.0, -4.0));
  expectHeldFor(b, 3);  // still silent
  b.wrench.silent = false;
  b.run(3);
  EXPECT_EQ(b.last.reason, SafetyReason::kStaleWrench);
  EXPECT_GT(b.arm.commands, commands);
  EXPECT_NEAR(b.last.twist_F[2], -2.4e-3 * 3.0, 1e-12);
}
