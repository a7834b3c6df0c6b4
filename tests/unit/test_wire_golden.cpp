// Golden messages and frames from ../shared/spec/INTERFACES.md (1.2 for the
// Meca500's text protocol, 2 for the ATI board's CAN protocol), each checked
// against both sides that speak it: the drivers' codecs (drivers/) and the
// emulators' own encoders and decoders (sim/). The two sides share no code,
// so each golden message is a separate check of each; the expected bytes are
// written out by hand from the interface description, never produced by
// either side.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <deque>
#include <string>
#include <vector>

#include "dentibot/drivers/ati_netcan_codec.h"
#include "dentibot/drivers/meca500_protocol.h"
#include "dentibot/sim/arm_plant.h"
#include "dentibot/sim/ati_board.h"
#include "dentibot/sim/meca500_emulator.h"
#include "dentibot/sim/meca500_text.h"
#include "dentibot/sim/sim_message_link.h"
#include "can_frames.h"

using namespace dentibot;

namespace {

// ---------------------------------------------------------------- Meca500

// The robot's side over the simulated link: commands in, replies out.
struct EmulatedRobot {
  explicit EmulatedRobot(bool ready = false) : arm(sim::ArmPlantConfig{}, control::JointVector::Zero()) {
    sim::Meca500EmulatorConfig c;
    c.activation_time = 0.0;
    c.homing_time = 0.0;
    c.start_activated_and_homed = ready;
    c.robot_clock_offset_us = 1'000'000;
    emulator = std::make_unique<sim::Meca500Emulator>(link.deviceSide(), arm, c);
    step();
    EXPECT_EQ(replies(), std::vector<std::string>{"[3000][Connected to Meca500 R3 v9.1.0]"});
  }
  void command(const std::string& text) {
    ASSERT_EQ(link.hostSide().send(text.data(), text.size()), hal::ChannelResult::kOk);
    step();
  }
  void step() {
    t += 0.001;
    arm.step(t - 0.001, 0.001);
    emulator->step(t);
  }
  std::vector<std::string> replies() {
    std::vector<std::string> out;
    char buf[300];
    std::size_t n = 0;
    while (link.hostSide().receive(buf, sizeof buf, n, 0) == hal::ChannelResult::kOk) out.emplace_back(buf, n);
    return out;
  }
  std::string reply() {
    const auto r = replies();
    if (r.size() == 1) return r[0];
    char count[32];
    std::snprintf(count, sizeof count, "(%zu replies)", r.size());
    return count;
  }
  sim::SimMessageLink link;
  sim::ArmPlant arm;
  std::unique_ptr<sim::Meca500Emulator> emulator;
  double t = 0.0;
};

TEST(GoldenMeca500, TheEmulatedRobotAnswersAsTheInterfaceSays) {
  EmulatedRobot robot;
  robot.command("GetStatusRobot");
  EXPECT_EQ(robot.reply(), "[2007][0,0,0,0,0,0,1]");
  robot.command("MoveJointsVel(1,0,0,0,0,0)");
  EXPECT_EQ(robot.reply(), "[1005][Motors must be activated.]");
  robot.command("ActivateRobot");
  robot.step();
  EXPECT_EQ(robot.reply(), "[2000][Motors activated.]");
  robot.command("MoveJointsVel(1,0,0,0,0,0)");
  EXPECT_EQ(robot.reply(), "[1006][Robot must be homed.]");
  robot.command("Home");
  robot.step();
  EXPECT_EQ(robot.reply(), "[2002][Homing done.]");
  robot.command("ResetError");
  EXPECT_EQ(robot.reply(), "[2006][There was no error to reset.]");
  robot.command("GetStatusRobot");
  EXPECT_EQ(robot.reply(), "[2007][1,1,0,0,0,0,1]");
  robot.command("GetJoints");
  EXPECT_EQ(robot.reply(), "[2026][0.000000,0.000000,0.000000,0.000000,0.000000,0.000000]");
  robot.command("PauseMotion");
  EXPECT_EQ(robot.reply(), "[2042][Motion paused.]");
  robot.command("ResumeMotion");
  EXPECT_EQ(robot.reply(), "[2043][Motion resumed.]");
  robot.command("ClearMotion");
  EXPECT_EQ(robot.reply(), "[2044][The motion was cleared.]");
  robot.command("SetRealTimeMonitoring(2210)");
  EXPECT_EQ(robot.reply(), "[2117][2210]");
  robot.command("DeactivateRobot");
  EXPECT_EQ(robot.reply(), "[2004][Motors deactivated.]");
}

TEST(GoldenMeca500, CommandsAreCaseInsensitiveAndNoArgumentCommandsHaveNoParentheses) {
  EmulatedRobot robot;
  robot.command("activaterobot");
  robot.step();
  EXPECT_EQ(robot.reply(), "[2000][Motors activated.]");
  robot.command("GETSTATUSROBOT\n");  // a newline may end a message too
  EXPECT_EQ(robot.reply(), "[2007][1,0,0,0,0,0,1]");
}

TEST(GoldenMeca500, ErrorsByClass) {
  EmulatedRobot robot(true);
  robot.command("MoveJointsVelocity(1,2,3,4,5,6)");
  EXPECT_EQ(robot.reply(), "[1001][Unknown command.]");
  robot.command("MoveJointsVel(1,2,3,4,5,6");
  EXPECT_EQ(robot.reply(), "[1002][Syntax error.]");
  robot.command("MoveJointsVel(1,2,x,4,5,6)");
  EXPECT_EQ(robot.reply(), "[1002][Syntax error.]");
  robot.command("MoveJointsVel(1,2,3)");
  EXPECT_EQ(robot.reply(), "[1003][Argument error.]");
  robot.command("MoveJointsVel(1,2,3,4,5,nan)");
  EXPECT_EQ(robot.reply(), "[1003][Argument error.]");
  robot.command("SetVelTimeout(2)");  // 0.001-1 s
  EXPECT_EQ(robot.reply(), "[1003][Argument error.]");
  robot.command("SetMonitoringInterval(0.0005)");  // 1 ms - 1 s
  EXPECT_EQ(robot.reply(), "[1003][Argument error.]");
  robot.emulator->injectError(robot.t);
  EXPECT_EQ(robot.reply(), "[3005][Motion error.]");
  robot.command("MoveJointsVel(1,0,0,0,0,0)");
  EXPECT_EQ(robot.reply(), "[1011][The robot is in error.]");
  robot.command("ResetError");
  EXPECT_EQ(robot.reply(), "[2005][The error was reset.]");
  EXPECT_EQ(robot.emulator->rejectedCommands(), 8u);
}

TEST(GoldenMeca500, VelocityStreamingInDegreesPerSecondAndMonitoringRecords) {
  EmulatedRobot robot(true);
  // As the driver writes them (below) and as a person would type them.
  robot.command("MoveJointsVel(10.000000,-5.500000,0.000000,0.000000,0.000000,0.000000)");
  EXPECT_TRUE(robot.replies().empty());  // queued: no reply on success
  robot.command("MoveJointsVel( 10 , -5.5e0 ,+0,0,0,0 )");
  EXPECT_TRUE(robot.replies().empty());
  EXPECT_EQ(robot.emulator->velocityCommands(), 2u);
  for (int i = 0; i < 200; ++i) robot.step();
  robot.replies();
  // Monitoring records on the control port: [2210][t,q1..q6] then [2230][t].
  robot.command("SetRealTimeMonitoring(2210)");
  robot.command("SetMonitoringInterval(0.005)");
  robot.command("SetCtrlPortMonitoring(1)");
  const auto r = robot.replies();
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0], "[2117][2210]");
  // The stamp: integer microseconds of the robot's clock (1 s offset + t),
  // then the six joint positions in degrees.
  const long long t_us = std::llround(robot.t * 1e6) + 1'000'000;
  const control::JointVector enc = robot.arm.encoders();
  char expected[200];
  std::snprintf(expected, sizeof expected, "[2210][%lld,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f]", t_us,
                control::radToDeg(enc[0]), control::radToDeg(enc[1]), control::radToDeg(enc[2]),
                control::radToDeg(enc[3]), control::radToDeg(enc[4]), control::radToDeg(enc[5]));
  EXPECT_EQ(r[1], expected);
  EXPECT_EQ(r[2], "[2230][" + std::to_string(t_us) + "]");
  // The arm moved by the commanded joint speeds (+10 and -5.5 deg/s).
  EXPECT_GT(control::radToDeg(enc[0]), 0.5);
  EXPECT_LT(control::radToDeg(enc[1]), -0.25);
}

TEST(GoldenMeca500, TheDriversCodecWritesAndReadsTheGoldenMessages) {
  char buf[256];
  namespace meca = drivers::meca;
  ASSERT_GT(meca::formatCommand(buf, sizeof buf, "ActivateRobot"), 0u);
  EXPECT_STREQ(buf, "ActivateRobot");
  const double w[6] = {10.0, -5.5, 0, 0, 0, 0};
  ASSERT_GT(meca::formatCommand(buf, sizeof buf, "MoveJointsVel", w, 6), 0u);
  EXPECT_STREQ(buf, "MoveJointsVel(10.000000,-5.500000,0.000000,0.000000,0.000000,0.000000)");
  const double timeout = 0.05;
  ASSERT_GT(meca::formatCommand(buf, sizeof buf, "SetVelTimeout", &timeout, 1), 0u);
  EXPECT_STREQ(buf, "SetVelTimeout(0.050000)");

  meca::Reply r;
  const std::string connected = "[3000][Connected to Meca500 R3 v9.1.0]";
  ASSERT_TRUE(meca::parseReply(connected.data(), connected.size(), r));
  EXPECT_EQ(r.code, 3000);
  EXPECT_EQ(std::string(r.payload, r.payload_length), "Connected to Meca500 R3 v9.1.0");
  const std::string garbage_first = "\x01junk[2007][1,1,0,1,0,0,1]";  // ignored up to the first '['
  ASSERT_TRUE(meca::parseReply(garbage_first.data(), garbage_first.size(), r));
  meca::StatusRobot s;
  ASSERT_TRUE(meca::parseStatusRobot(r, s));
  EXPECT_TRUE(s.activated && s.homed && !s.simulation && s.error && !s.paused && !s.end_of_block && s.end_of_movement);
  const std::string record = "[2210][1234567,0.5,-90,45.25,0,1e-3,180]";
  ASSERT_TRUE(meca::parseReply(record.data(), record.size(), r));
  meca::RtJoints j;
  ASSERT_TRUE(meca::parseRtJoints(r, j));
  EXPECT_EQ(j.t_us, 1234567);
  EXPECT_EQ(j.q_deg, (std::array<double, 6>{0.5, -90, 45.25, 0, 1e-3, 180}));
  const std::string another = "[3001][Another user is already connected, closing connection.]";
  ASSERT_TRUE(meca::parseReply(another.data(), another.size(), r));
  EXPECT_EQ(r.code, meca::kAnotherClient);
  const std::string error = "[1005][Motors must be activated.]";
  ASSERT_TRUE(meca::parseReply(error.data(), error.size(), r));
  EXPECT_TRUE(meca::isCommandError(r.code));
  EXPECT_TRUE(meca::isStatusError(meca::kMotionError));
}

TEST(GoldenMeca500, TheEmulatorsCodecReadsAndWritesTheGoldenMessages) {
  namespace text = sim::meca_text;
  text::Request rq;
  ASSERT_EQ(text::parseRequest("MoveJointsVel(10.000000,-5.500000,0.000000,0.000000,0.000000,0.000000)", rq),
            text::RequestError::kNone);
  EXPECT_TRUE(text::isNamed(rq, "movejointsvel"));
  ASSERT_EQ(rq.arguments, 6);
  EXPECT_EQ(rq.argument[0], 10.0);
  EXPECT_EQ(rq.argument[1], -5.5);
  ASSERT_EQ(text::parseRequest("SetVelTimeout(0.050000)", rq), text::RequestError::kNone);
  EXPECT_EQ(rq.argument[0], 0.05);
  ASSERT_EQ(text::parseRequest("Home", rq), text::RequestError::kNone);
  EXPECT_EQ(rq.arguments, 0);
  EXPECT_EQ(text::parseRequest("(1)", rq), text::RequestError::kSyntax);
  EXPECT_EQ(text::parseRequest("Move(1,,2)", rq), text::RequestError::kSyntax);
  EXPECT_EQ(text::parseRequest("Move(1,2,)", rq), text::RequestError::kSyntax);
  EXPECT_EQ(text::parseRequest("Move(1,2,3,4,5,6,7,8,9)", rq), text::RequestError::kTooManyArguments);
  EXPECT_EQ(text::parseRequest("Move(inf)", rq), text::RequestError::kNotFinite);

  char buf[128];
  ASSERT_GT(text::writeResponse(buf, sizeof buf, 3000, "Connected to Meca500 R3 v9.1.0"), 0u);
  EXPECT_STREQ(buf, "[3000][Connected to Meca500 R3 v9.1.0]");
  const double q[6] = {0.5, -90, 45.25, 0, 1e-3, 180};
  ASSERT_GT(text::writeStampedValues(buf, sizeof buf, 2210, 1234567, q, 6), 0u);
  EXPECT_STREQ(buf, "[2210][1234567,0.500000,-90.000000,45.250000,0.000000,0.001000,180.000000]");
  ASSERT_GT(text::writeStampedValues(buf, sizeof buf, 2230, 1234567, nullptr, 0), 0u);
  EXPECT_STREQ(buf, "[2230][1234567]");
  // Too small a buffer: nothing, never a cut message.
  EXPECT_EQ(text::writeResponse(buf, 10, 3000, "Connected"), 0u);
}

TEST(GoldenMeca500, EachSideReadsWhatTheOtherWrites) {
  namespace text = sim::meca_text;
  char buf[256];
  const double w[6] = {1.25, -0.000001, 359.999999, -180, 42, 0};
  ASSERT_GT(drivers::meca::formatCommand(buf, sizeof buf, "MoveJointsVel", w, 6), 0u);
  text::Request rq;
  ASSERT_EQ(text::parseRequest(buf, rq), text::RequestError::kNone);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(rq.argument[i], w[i]) << i;
  ASSERT_GT(text::writeStampedValues(buf, sizeof buf, 2210, 987654321, w, 6), 0u);
  drivers::meca::Reply r;
  drivers::meca::RtJoints j;
  ASSERT_TRUE(drivers::meca::parseReply(buf, std::strlen(buf), r));
  ASSERT_TRUE(drivers::meca::parseRtJoints(r, j));
  EXPECT_EQ(j.t_us, 987654321);
  for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(j.q_deg[i], w[i]) << i;
}

// ---------------------------------------------------------------- ATI board

// A bus the test holds both ends of: what the board sends is kept in order.
class TestBus final : public hal::CanBus {
 public:
  hal::CanIoResult send(const hal::CanFrame& f) override {
    sent.push_back(f);
    return hal::CanIoResult::kOk;
  }
  hal::CanIoResult receive(hal::CanFrame& f, hal::TimeNs) override {
    if (incoming.empty()) return hal::CanIoResult::kWouldBlock;
    f = incoming.front();
    incoming.pop_front();
    return hal::CanIoResult::kOk;
  }
  hal::CanBusCounters counters() const override { return {}; }
  std::deque<hal::CanFrame> incoming;
  std::vector<hal::CanFrame> sent;
};

std::string hex(const hal::CanFrame& f) {
  char s[40];
  int n = std::snprintf(s, sizeof s, "%03X#", static_cast<unsigned>(f.id));
  for (int i = 0; i < f.len; ++i) n += std::snprintf(s + n, sizeof s - static_cast<std::size_t>(n), "%02X", f.data[i]);
  return s;
}

std::vector<std::string> answer(sim::AtiBoard& board, TestBus& bus, const hal::CanFrame& rq) {
  bus.sent.clear();
  bus.incoming.push_back(rq);
  board.process();
  std::vector<std::string> out;
  for (const auto& f : bus.sent) out.push_back(hex(f));
  return out;
}

using V = std::vector<std::string>;

TEST(GoldenAti, TheBoardAnswersEveryRequestAsTheInterfaceSays) {
  TestBus bus;
  sim::AtiBoardConfig c;  // base id 0x20: ids 0x200..0x20F
  c.gauge_bias = {100, -100, 1000, -1000, 40000, -40000};  // no wrench: the gauges read the bias (clipped)
  c.status_word = 0x8001;                                  // any error + watchdog reset
  sim::AtiBoard board(bus, c);
  // Gauges: op 0x0 DLC 8 = status, sg0, sg2, sg4; op 0x1 DLC 6 = sg1, sg3, sg5.
  EXPECT_EQ(answer(board, bus, test_support::canFrame(0x200, {})), (V{"200#8001006403E87FFF", "201#FF9CFC188000"}));
  board.setReportedRow(1, -2.5f);  // -2.5f = 0xC0200000
  EXPECT_EQ(answer(board, bus, test_support::canFrame(0x202, {0x01})),
            (V{"202#C0200000C0200000", "203#C0200000C0200000", "204#C0200000C0200000"}));
  EXPECT_TRUE(answer(board, bus, test_support::canFrame(0x202, {0x06})).empty());  // no axis 6
  board.setReportedCountsPerUnit(1000000, 0x01020304);
  EXPECT_EQ(answer(board, bus, test_support::canFrame(0x207, {})), (V{"207#000F424001020304"}));
  EXPECT_EQ(answer(board, bus, test_support::canFrame(0x208, {})), (V{"208#0203"}));  // N, N*m
  EXPECT_EQ(answer(board, bus, test_support::canFrame(0x206, {0x03})), (V{"206#03"}));
  EXPECT_TRUE(answer(board, bus, test_support::canFrame(0x206, {0x10})).empty());  // slots 0-15
  EXPECT_TRUE(answer(board, bus, test_support::canFrame(0x20C, {})).empty());      // reset: no response
  // Another board's ids, extended and remote frames are not for this board.
  EXPECT_TRUE(answer(board, bus, test_support::canFrame(0x210, {})).empty());
  EXPECT_TRUE(answer(board, bus, test_support::canFrame(0x200 | hal::CanFrame::kEffFlag, {})).empty());
  EXPECT_TRUE(answer(board, bus, test_support::canFrame(0x200 | hal::CanFrame::kRtrFlag, {})).empty());
}

TEST(GoldenAti, TheCalibrationMatrixGoesOutAsBigEndianFloat32ByRow) {
  TestBus bus;
  sim::AtiBoard board(bus, sim::AtiBoardConfig{});
  const auto& row = board.calibration().matrix[4];
  auto bits = [](float f) {
    std::uint32_t u = 0;
    std::memcpy(&u, &f, 4);
    char s[9];
    std::snprintf(s, sizeof s, "%08X", u);
    return std::string(s);
  };
  EXPECT_EQ(answer(board, bus, test_support::canFrame(0x202, {0x04})),
            (V{"202#" + bits(row[0]) + bits(row[1]), "203#" + bits(row[2]) + bits(row[3]),
               "204#" + bits(row[4]) + bits(row[5])}));
}

TEST(GoldenAti, TheDriversCodecWritesAndReadsTheGoldenFrames) {
  namespace ati = drivers::ati;
  EXPECT_EQ(hex(ati::request(0x20, ati::kReadGauges)), "200#");
  EXPECT_EQ(hex(ati::request(0x20, ati::kReadCalibrationRow, 5)), "202#05");
  EXPECT_EQ(hex(ati::request(0x20, ati::kSetActiveCalibration, 0)), "206#00");
  EXPECT_EQ(hex(ati::request(0x20, ati::kCountsPerUnit)), "207#");
  EXPECT_EQ(hex(ati::request(0x20, ati::kUnitCodes)), "208#");
  EXPECT_EQ(hex(ati::request(0x20, ati::kReset)), "20C#");
  EXPECT_EQ(hex(ati::request(0x7F, ati::kFirmwareVersion)), "7FF#");
  ati::GaugeAssembler a;
  ati::GaugeSample s;
  EXPECT_FALSE(a.feed(test_support::canFrame(0x200, {0x80, 0x01, 0x00, 0x64, 0x03, 0xE8, 0x7F, 0xFF}), s));
  ASSERT_TRUE(a.feed(test_support::canFrame(0x201, {0xFF, 0x9C, 0xFC, 0x18, 0x80, 0x00}), s));
  EXPECT_EQ(s.status, 0x8001);
  EXPECT_EQ(s.sg, (std::array<std::int16_t, 6>{100, -100, 1000, -1000, 32767, -32768}));
  EXPECT_TRUE(s.saturated);
  const std::uint8_t minus_2_5[4] = {0xC0, 0x20, 0x00, 0x00};
  EXPECT_EQ(ati::readF32(minus_2_5), -2.5f);
  const std::uint8_t counts[4] = {0x00, 0x0F, 0x42, 0x40};
  EXPECT_EQ(ati::readU32(counts), 1000000u);
  EXPECT_EQ(ati::forceUnitToNewton(2), 1.0);
  EXPECT_EQ(ati::torqueUnitToNewtonMetre(3), 1.0);
  EXPECT_NEAR(ati::forceUnitToNewton(1), 4.4482216152605, 1e-12);  // lbf
  EXPECT_NEAR(ati::torqueUnitToNewtonMetre(4), 1e-3, 1e-15);       // N*mm
}

}  // namespace
