// The Meca500 text protocol: the codec against hand-written messages, and
// the driver's state machine against the emulated robot on the simulated
// link (bring-up from cold, joint records, velocity streaming, errors,
// timeouts, stale data, a lost connection).
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <cstring>
#include <string>

#include "dentibot/drivers/meca500_driver.h"
#include "dentibot/drivers/meca500_protocol.h"
#include "dentibot/sim/meca500_emulator.h"
#include "dentibot/sim/sim_message_link.h"
#include "manual_clock.h"

using namespace dentibot;
namespace meca = drivers::meca;
using drivers::Meca500State;

namespace {
meca::Reply reply(const char* s) {
  meca::Reply r;
  EXPECT_TRUE(meca::parseReply(s, std::strlen(s), r)) << s;
  return r;
}
}  // namespace

TEST(MecaCodec, RepliesIgnoreWhatComesBeforeTheFirstBracket) {
  const meca::Reply r = reply("garbage[2026][1.5,-2,3e-1,0,0,0]");
  EXPECT_EQ(r.code, 2026);
  EXPECT_EQ(std::string(r.payload, r.payload_length), "1.5,-2,3e-1,0,0,0");
  double v[6];
  int n = 0;
  ASSERT_TRUE(meca::parseNumbers(r.payload, r.payload_length, v, 6, n));
  ASSERT_EQ(n, 6);
  EXPECT_EQ(v[0], 1.5);
  EXPECT_EQ(v[1], -2.0);
  EXPECT_EQ(v[2], 0.3);
  EXPECT_EQ(reply("[3000][Connected to Meca500 R3 v9.1.0]").code, 3000);
  meca::Reply bare;
  ASSERT_TRUE(meca::parseReply("[2230]", 6, bare));
  EXPECT_EQ(bare.payload_length, 0u);
  for (const char* bad : {"", "[12a4][x]", "[2000", "[2000]x", "[2000][open", "no bracket"}) {
    meca::Reply r2;
    EXPECT_FALSE(meca::parseReply(bad, std::strlen(bad), r2)) << bad;
  }
}

TEST(MecaCodec, NumbersAreStrictAndMatchStrtod) {
  double v[8];
  int n = 0;
  for (const char* bad : {"1,,2", "1,", ",1", "1.2.3", "abc", "1e", "--1", "1 2"}) {
    EXPECT_FALSE(meca::parseNumbers(bad, std::strlen(bad), v, 8, n)) << bad;
  }
  EXPECT_FALSE(meca::parseNumbers("1,2,3", 5, v, 2, n));  // too many
  ASSERT_TRUE(meca::parseNumbers(" 12 , -0.5", 10, v, 8, n));
  EXPECT_EQ(n, 2);
  // Against the C library on numbers of the protocol's shapes.
  for (const char* s : {"123456789.123456", "-0.000001", "17.5E-3", "1e10", "0.1", "359.999999", "-180.000000",
                        "1234567"}) {
    ASSERT_TRUE(meca::parseNumbers(s, std::strlen(s), v, 1, n)) << s;
    EXPECT_EQ(v[0], std::strtod(s, nullptr)) << s;
  }
}

TEST(MecaCodec, FormattedNumbersComeBackWithinHalfAMicroUnit) {
  char buf[256];
  std::uint64_t x = 0x9E3779B97F4A7C15ULL;
  for (int k = 0; k < 2000; ++k) {
    double args[6];
    for (double& a : args) {
      x ^= x << 13;
      x ^= x >> 7;
      x ^= x << 17;
      a = (static_cast<double>(x >> 11) / 9007199254740992.0 - 0.5) * 720.0;
    }
    const std::size_t len = meca::formatCommand(buf, sizeof buf, "MoveJointsVel", args, 6);
    ASSERT_GT(len, 0u);
    meca::Command c;
    ASSERT_TRUE(meca::parseCommand(buf, len, c)) << buf;
    EXPECT_TRUE(meca::commandIs(c, "movejointsvel"));
    ASSERT_EQ(c.arg_count, 6);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(c.args[static_cast<std::size_t>(i)], args[i], 5.0000001e-7) << buf;
  }
  const double neg = -0.0000004;  // rounds to zero: no "-0.000000"
  ASSERT_GT(meca::formatCommand(buf, sizeof buf, "X", &neg, 1), 0u);
  EXPECT_STREQ(buf, "X(0.000000)");
  EXPECT_EQ(meca::formatCommand(buf, 8, "MoveJointsVel", &neg, 1), 0u);  // too small
  const double nan = std::nan("");
  EXPECT_EQ(meca::formatCommand(buf, sizeof buf, "X", &nan, 1), 0u);
  const double q[6] = {1, -2.5, 3, 0, 0, 90};
  ASSERT_GT(meca::formatReplyNumbers(buf, sizeof buf, 2210, 1234567, q, 6), 0u);
  EXPECT_STREQ(buf, "[2210][1234567,1.000000,-2.500000,3.000000,0.000000,0.000000,90.000000]");
  meca::RtJoints j;
  ASSERT_TRUE(meca::parseRtJoints(reply(buf), j));
  EXPECT_EQ(j.t_us, 1234567);
  EXPECT_EQ(j.q_deg[1], -2.5);
  // A stamp beyond the 64-bit range is refused (it was an out-of-range
  // conversion, undefined behaviour that UBSan reports).
  EXPECT_FALSE(meca::parseRtJoints(reply("[2210][1e19,0,0,0,0,0,0]"), j));
  EXPECT_FALSE(meca::parseRtJoints(reply("[2210][-1,0,0,0,0,0,0]"), j));
  EXPECT_FALSE(meca::parseRtJoints(reply("[2210][1.5,0,0,0,0,0,0]"), j));
}

TEST(MecaCodec, StatusAndCommands) {
  meca::StatusRobot s;
  ASSERT_TRUE(meca::parseStatusRobot(reply("[2007][1,1,0,1,0,0,1]"), s));
  EXPECT_TRUE(s.activated && s.homed && !s.simulation && s.error && !s.paused && s.end_of_movement);
  EXPECT_FALSE(meca::parseStatusRobot(reply("[2007][1,1,0,2,0,0,1]"), s));
  EXPECT_FALSE(meca::parseStatusRobot(reply("[2007][1,1,0,0,0,0]"), s));
  meca::Command c;
  ASSERT_TRUE(meca::parseCommand("ActivateRobot", 13, c));
  EXPECT_FALSE(c.has_parentheses);
  ASSERT_TRUE(meca::parseCommand("SetVelTimeout(0.05)\n", 20, c));
  EXPECT_EQ(c.arg_count, 1);
  EXPECT_EQ(c.args[0], 0.05);
  EXPECT_FALSE(meca::parseCommand("Move(1,2", 8, c));
  EXPECT_FALSE(meca::parseCommand("(1)", 3, c));
  EXPECT_FALSE(meca::commandIs(c, "Move"));
}

namespace {
// The driver and the emulated robot on the simulated link, advanced in 1 ms
// plant steps; the driver is polled every 10 ms, as the executive does.
struct Rig {
  explicit Rig(sim::Meca500EmulatorConfig ec = {}) : arm(sim::ArmPlantConfig{}, control::JointVector::Zero()),
                                                     emulator(link.deviceSide(), arm, ec) {}
  test_support::ManualClock clock;
  sim::SimMessageLink link;
  sim::ArmPlant arm;
  sim::Meca500Emulator emulator;
  drivers::Meca500Driver driver{link.hostSide(), clock, drivers::Meca500DriverConfig{}};
  hal::JointSample sample;
  int steps = 0;
  void run(double seconds, const std::array<double, 6>* qdot = nullptr) {
    const int n = static_cast<int>(std::lround(seconds * 1000));
    for (int k = 0; k < n; ++k) {
      ++steps;
      clock.t = static_cast<hal::TimeNs>(steps) * 1'000'000;
      arm.step(steps * 1e-3, 1e-3);
      emulator.step(steps * 1e-3);
      if (steps % 10 == 0) {
        driver.readJoints(sample);
        if (qdot != nullptr) driver.commandJointVelocity(*qdot);
      }
    }
  }
};
}  // namespace

TEST(Meca500Driver, BringsTheRobotUpFromColdThenStreamsJoints) {
  sim::Meca500EmulatorConfig ec;
  ec.activation_time = 0.2;
  ec.homing_time = 0.5;
  Rig rig(ec);
  EXPECT_EQ(rig.driver.state(), Meca500State::kWaitBanner);
  rig.run(0.05);
  EXPECT_EQ(rig.driver.state(), Meca500State::kActivate);
  EXPECT_EQ(rig.sample.health.status, hal::DeviceStatus::kNotStarted);  // records come, robot not ready
  rig.run(0.2);
  EXPECT_EQ(rig.driver.state(), Meca500State::kHome);
  EXPECT_TRUE(rig.sample.status.activated);
  rig.run(0.5);
  ASSERT_EQ(rig.driver.state(), Meca500State::kRun);
  EXPECT_TRUE(rig.emulator.activated() && rig.emulator.homed());
  rig.run(0.02);
  EXPECT_EQ(rig.sample.health.status, hal::DeviceStatus::kOk);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_NEAR(rig.sample.q_rad[i], rig.arm.encoders()[static_cast<int>(i)], 1e-8);
  EXPECT_EQ(rig.driver.counters().malformed, 0u);
  EXPECT_EQ(rig.driver.counters().failures, 0u);
  EXPECT_EQ(rig.emulator.rejectedCommands(), 0u);
  // One record per 10 ms tick, stamped by the robot's clock.
  const std::uint32_t seq = rig.sample.health.sequence;
  const std::int64_t t_us = rig.sample.robot_time_us;
  rig.run(0.1);
  EXPECT_EQ(rig.sample.health.sequence - seq, 10u);
  EXPECT_EQ(rig.sample.robot_time_us - t_us, 100'000);
}

TEST(Meca500Driver, StreamsVelocityInDegreesPerSecondAndTheRobotsTimeoutStopsIt) {
  sim::Meca500EmulatorConfig ec;
  ec.start_activated_and_homed = true;
  Rig rig(ec);
  rig.run(0.03);
  ASSERT_EQ(rig.driver.state(), Meca500State::kRun);
  const std::array<double, 6> qdot{0.1, -0.05, 0, 0, 0, 0.2};  // rad/s
  const double q0 = rig.arm.q()[0];
  rig.run(1.0, &qdot);
  EXPECT_NEAR(rig.arm.qdot()[0], 0.1, 1e-6);
  EXPECT_NEAR(rig.arm.qdot()[5], 0.2, 1e-6);
  // 1 s at 0.1 rad/s less the first tick's delay and the 15 ms lag.
  EXPECT_NEAR(rig.arm.q()[0] - q0, 0.1 * (1.0 - 0.01 - 0.015 - 0.001), 2e-3);
  EXPECT_GE(rig.emulator.velocityCommands(), 99u);
  rig.run(0.4);  // commands stop: the SetVelTimeout (50 ms) brings the arm to rest
  EXPECT_LT(rig.arm.qdot().cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_TRUE(rig.driver.stop());
}

TEST(Meca500Driver, ARobotErrorRefusesMotionUntilReset) {
  sim::Meca500EmulatorConfig ec;
  ec.start_activated_and_homed = true;
  Rig rig(ec);
  rig.run(0.03);
  ASSERT_EQ(rig.driver.state(), Meca500State::kRun);
  rig.emulator.injectError(rig.steps * 1e-3);
  rig.run(0.02);
  EXPECT_EQ(rig.driver.state(), Meca500State::kError);
  EXPECT_EQ(rig.sample.health.status, hal::DeviceStatus::kDeviceError);
  EXPECT_EQ(rig.sample.status.last_error_code, 3005);
  EXPECT_FALSE(rig.driver.commandJointVelocity({0.1, 0, 0, 0, 0, 0}));
  // A reply nobody asked for does not leave Error: only the operator's reset does.
  const char* unsolicited = "[2005][The error was reset.]";
  rig.link.deviceSide().send(unsolicited, std::strlen(unsolicited));
  rig.run(0.05);
  EXPECT_EQ(rig.driver.state(), Meca500State::kError);
  ASSERT_TRUE(rig.driver.resetError());
  rig.run(0.1);  // reset, then the robot's state is checked again
  EXPECT_EQ(rig.driver.state(), Meca500State::kRun);
  EXPECT_FALSE(rig.emulator.inError());
  const std::array<double, 6> qdot{0.1, 0, 0, 0, 0, 0};
  rig.run(0.2, &qdot);
  EXPECT_NEAR(rig.arm.qdot()[0], 0.1, 1e-6);
}

TEST(Meca500Driver, SilenceCountsFailuresThenGivesUp) {
  // A port that never answers: no banner within 2 s, then the configuration
  // gets no [2117] within 1 s, twice more: Failed after three failures.
  test_support::ManualClock clock;
  sim::SimMessageLink link;
  drivers::Meca500Driver driver(link.hostSide(), clock);
  hal::JointSample s;
  for (int k = 0; k < 600 && driver.state() != Meca500State::kFailed; ++k) {
    clock.t += 10'000'000;
    driver.readJoints(s);
  }
  EXPECT_EQ(driver.state(), Meca500State::kFailed);
  EXPECT_EQ(driver.counters().failures, 3u);
  // Each deadline is noticed at the first 10 ms poll after it.
  EXPECT_NEAR(static_cast<double>(clock.t) * 1e-9, 2.0 + 1.0 + 1.0, 0.035);
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kTransportError);
}

TEST(Meca500Driver, MissingRecordsMakeTheJointsStaleAndADisconnectFails) {
  sim::Meca500EmulatorConfig ec;
  ec.start_activated_and_homed = true;
  Rig rig(ec);
  rig.run(0.05);
  ASSERT_EQ(rig.sample.health.status, hal::DeviceStatus::kOk);
  rig.emulator.setMonitoringPaused(true);
  rig.run(0.03);
  EXPECT_EQ(rig.sample.health.status, hal::DeviceStatus::kOk);  // 30 ms: still within the limit
  rig.run(0.01);
  EXPECT_EQ(rig.sample.health.status, hal::DeviceStatus::kStale);
  rig.emulator.setMonitoringPaused(false);
  rig.run(0.02);
  EXPECT_EQ(rig.sample.health.status, hal::DeviceStatus::kOk);
  rig.link.disconnect();
  rig.run(0.02);
  EXPECT_EQ(rig.driver.state(), Meca500State::kReconnect);
  EXPECT_EQ(rig.sample.health.status, hal::DeviceStatus::kTransportError);
  EXPECT_FALSE(rig.driver.commandJointVelocity({0.1, 0, 0, 0, 0, 0}));
  // This link cannot be re-opened: after max_reconnects attempts, one a second, Failed.
  rig.run(29.0);
  EXPECT_EQ(rig.driver.state(), Meca500State::kReconnect);
  rig.run(1.1);
  EXPECT_EQ(rig.driver.state(), Meca500State::kFailed);
  EXPECT_EQ(rig.driver.counters().disconnects, 1u);
}

TEST(Meca500Driver, AStatusInRunSayingNotReadyLeavesRun) {
  for (const char* status : {"[2007][1,1,0,0,1,0,0]", "[2007][0,1,0,0,0,0,0]", "[2007][1,0,0,0,0,0,0]"}) {
    sim::Meca500EmulatorConfig ec;
    ec.start_activated_and_homed = true;
    Rig rig(ec);
    rig.run(0.05);
    ASSERT_EQ(rig.driver.state(), Meca500State::kRun);
    rig.link.deviceSide().send(status, std::strlen(status));  // paused, deactivated, not homed
    rig.run(0.02);
    EXPECT_EQ(rig.driver.state(), Meca500State::kError) << status;
    EXPECT_FALSE(rig.driver.commandJointVelocity({0.1, 0, 0, 0, 0, 0})) << status;
  }
}

TEST(Meca500Driver, StopWhileHomingClearsTheMotion) {
  sim::Meca500EmulatorConfig ec;
  ec.activation_time = 0.05;
  ec.homing_time = 2.0;
  Rig rig(ec);
  rig.run(0.2);
  ASSERT_EQ(rig.driver.state(), Meca500State::kHome);
  ASSERT_TRUE(rig.driver.stop());
  rig.run(0.001);  // what reached the robot: the stop
  EXPECT_TRUE(rig.emulator.lastCommandIs("ClearMotion"));
}

TEST(Meca500Driver, AFloodOfRecordsIsDrainedOverSeveralPolls) {
  sim::Meca500EmulatorConfig ec;
  ec.start_activated_and_homed = true;
  Rig rig(ec);
  rig.run(0.05);
  ASSERT_EQ(rig.driver.state(), Meca500State::kRun);
  const std::uint32_t before = rig.driver.counters().messages;
  const char* rec = "[2210][1000,1,2,3,4,5,6]";
  int queued = 0;
  while (rig.link.deviceSide().send(rec, std::strlen(rec)) == hal::ChannelResult::kOk && queued < 200) ++queued;
  rig.driver.poll();
  EXPECT_EQ(rig.driver.counters().messages - before, 64u);  // max_messages_per_poll
  rig.driver.poll();
  EXPECT_EQ(rig.driver.counters().messages - before, static_cast<std::uint32_t>(std::min(queued, 128)));
}

TEST(Meca500Emulator, RefusesMotionBeforeActivationAndHoming) {
  sim::SimMessageLink link;
  sim::ArmPlant arm(sim::ArmPlantConfig{}, control::JointVector::Zero());
  sim::Meca500Emulator emu(link.deviceSide(), arm);
  hal::MessageChannel& host = link.hostSide();
  auto exchange = [&](const char* cmd, double t) {
    host.send(cmd, std::strlen(cmd));
    emu.step(t);
    std::string last;
    char buf[256];
    std::size_t n = 0;
    while (host.receive(buf, sizeof buf, n, 0) == hal::ChannelResult::kOk) {
      if (!last.empty()) last.push_back('|');
      last.append(buf, n);
    }
    return last;  // every reply of this step, in order
  };
  EXPECT_EQ(exchange("GetStatusRobot", 0.001), "[3000][Connected to Meca500 R3 v9.1.0]|[2007][0,0,0,0,0,0,1]");
  EXPECT_EQ(exchange("MoveJointsVel(1,0,0,0,0,0)", 0.002).substr(0, 6), "[1005]");
  EXPECT_EQ(exchange("Home", 0.003).substr(0, 6), "[1005]");
  EXPECT_EQ(exchange("MoveJointsVel(1,0,0)", 0.004).substr(0, 6), "[1003]");
  EXPECT_EQ(exchange("Dance", 0.005).substr(0, 6), "[1001]");
  EXPECT_EQ(exchange("SetVelTimeout(5)", 0.006).substr(0, 6), "[1003]");
  EXPECT_EQ(exchange("ActivateRobot", 0.5), "");  // activation takes 0.2 s
  emu.step(0.69);
  EXPECT_FALSE(emu.activated());
  const std::string replies = exchange("GetJoints", 0.7);
  EXPECT_EQ(replies.substr(0, 25), "[2026][0.000000,0.000000,");
  EXPECT_NE(replies.find("|[2000][Motors activated.]"), std::string::npos) << replies;
  EXPECT_TRUE(emu.activated());
  EXPECT_EQ(exchange("MoveJointsVel(1,0,0,0,0,0)", 0.6).substr(0, 6), "[1006]");
  EXPECT_EQ(arm.qdot().cwiseAbs().maxCoeff(), 0.0);
}

namespace {
void sendRecord(Rig& rig, std::int64_t t_us, const std::array<double, 6>& q_deg) {
  char msg[160];
  std::snprintf(msg, sizeof msg, "[2210][%lld,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f]", static_cast<long long>(t_us), q_deg[0],
                q_deg[1], q_deg[2], q_deg[3], q_deg[4], q_deg[5]);
  rig.link.deviceSide().send(msg, std::strlen(msg));
}
std::array<double, 6> degrees(const hal::JointSample& s) {
  std::array<double, 6> q{};
  for (std::size_t i = 0; i < 6; ++i) q[i] = s.q_rad[i] * 57.29577951308232;
  return q;
}
}  // namespace

TEST(Meca500Driver, ARecordTheArmCannotHaveProducedIsRefusedAndMarked) {
  sim::Meca500EmulatorConfig ec;
  ec.start_activated_and_homed = true;
  Rig rig(ec);
  rig.run(0.05);
  ASSERT_EQ(rig.sample.health.status, hal::DeviceStatus::kOk);
  rig.emulator.setMonitoringPaused(true);
  const std::array<double, 6> q = degrees(rig.sample);
  const std::int64_t t = rig.sample.robot_time_us;
  // 30 degrees in 1 ms on joint 1 (limit 150 deg/s).
  std::array<double, 6> far = q;
  far[0] += 30.0;
  sendRecord(rig, t + 1000, far);
  hal::JointSample s;
  rig.driver.readJoints(s);
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kInvalid);
  EXPECT_NEAR(s.q_rad[0], rig.sample.q_rad[0], 1e-12);  // the last good joints are kept
  // Beyond the joint range, however slowly.
  std::array<double, 6> out = q;
  out[1] = 95.0;
  sendRecord(rig, t + 10'000'000, out);
  rig.driver.readJoints(s);
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kInvalid);
  // The robot's clock going back.
  sendRecord(rig, t - 1000, q);
  rig.driver.readJoints(s);
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kInvalid);
  EXPECT_EQ(rig.driver.counters().implausible_records, 3u);
  // A plausible record again: accepted.
  std::array<double, 6> near = q;
  near[0] += 0.5;  // 0.5 deg in 10 ms: 50 deg/s
  sendRecord(rig, t + 10'000, near);
  rig.driver.readJoints(s);
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kOk);
  EXPECT_NEAR(s.q_rad[0] * 57.29577951308232, near[0], 1e-3);
}

TEST(Meca500Driver, AFrozenStreamWithRepeatedStampsGoesStale) {
  sim::Meca500EmulatorConfig ec;
  ec.start_activated_and_homed = true;
  Rig rig(ec);
  rig.run(0.05);
  ASSERT_EQ(rig.sample.health.status, hal::DeviceStatus::kOk);
  rig.emulator.setMonitoringPaused(true);
  const std::array<double, 6> q = degrees(rig.sample);
  const std::int64_t t = rig.sample.robot_time_us;
  // The robot keeps sending its last record unchanged (a frozen controller).
  for (int k = 0; k < 5; ++k) {
    sendRecord(rig, t, q);
    rig.run(0.01);
  }
  EXPECT_EQ(rig.sample.health.status, hal::DeviceStatus::kStale);
  EXPECT_GE(rig.driver.counters().repeated_records, 5u);
}
