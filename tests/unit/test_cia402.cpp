// CiA 402 handpiece drive: the codec against frames written out by hand from
// CiA 301 (expedited SDO, NMT, PDO layouts), and the driver against the
// drive emulator (sim/, its own encoding) across a socketpair carrying
// can_frame records, time moved by hand.
#include <gtest/gtest.h>
#include <sys/socket.h>

#include <cmath>

#include "dentibot/drivers/cia402_codec.h"
#include "dentibot/drivers/cia402_handpiece.h"
#include "dentibot/drivers/socketcan_bus.h"
#include "dentibot/sim/cia402_drive_emulator.h"
#include "manual_clock.h"

using namespace dentibot;
using namespace dentibot::drivers;
using dentibot::test_support::ManualClock;

namespace {

void expectBytes(const hal::CanFrame& f, std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  EXPECT_EQ(f.id, id);
  ASSERT_EQ(f.len, bytes.size());
  int i = 0;
  for (std::uint8_t b : bytes) EXPECT_EQ(f.data[i++], b) << "byte " << i - 1;
}

hal::CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  hal::CanFrame f;
  f.id = id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  int i = 0;
  for (std::uint8_t b : bytes) f.data[i++] = b;
  return f;
}

}  // namespace

TEST(CanopenCodec, GoldenFrames) {
  // Modes of operation = 3 on node 1: 2F 60 60 00 03 (1 byte, n = 3).
  expectBytes(canopen::sdoDownload(1, 0x6060, 0, 3, 1), 0x601, {0x2F, 0x60, 0x60, 0x00, 0x03, 0x00, 0x00, 0x00});
  // Profile acceleration 20000 = 0x4E20 on node 5: 23 83 60 00 20 4E 00 00.
  expectBytes(canopen::sdoDownload(5, 0x6083, 0, 20000, 4), 0x605, {0x23, 0x83, 0x60, 0x00, 0x20, 0x4E, 0x00, 0x00});
  // Heartbeat 50 ms (2 bytes, n = 2): 2B 17 10 00 32 00.
  expectBytes(canopen::sdoDownload(1, 0x1017, 0, 50, 2), 0x601, {0x2B, 0x17, 0x10, 0x00, 0x32, 0x00, 0x00, 0x00});
  expectBytes(canopen::sdoUpload(1, 0x6041, 0), 0x601, {0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0});
  expectBytes(canopen::nmt(canopen::NmtCommand::kStart, 1), 0x000, {0x01, 0x01});
  expectBytes(canopen::nmt(canopen::NmtCommand::kResetCommunication, 0), 0x000, {0x82, 0x00});
  // RPDO1: controlword 0x000F, target velocity -500 (0xFFFFFE0C).
  expectBytes(canopen::encodeRpdo1(0x201, {0x000F, -500}), 0x201, {0x0F, 0x00, 0x0C, 0xFE, 0xFF, 0xFF});

  canopen::SdoReply r = canopen::decodeSdoReply(1, frame(0x581, {0x60, 0x60, 0x60, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(r.kind, canopen::SdoReplyKind::kDownloadOk);
  EXPECT_EQ(r.index, 0x6060);
  r = canopen::decodeSdoReply(1, frame(0x581, {0x80, 0x83, 0x60, 0x00, 0x22, 0x00, 0x00, 0x08}));
  EXPECT_EQ(r.kind, canopen::SdoReplyKind::kAbort);
  EXPECT_EQ(r.value, 0x08000022U);
  EXPECT_STREQ(canopen::sdoAbortText(r.value), "data cannot be transferred because of the present device state");
  r = canopen::decodeSdoReply(1, frame(0x581, {0x4B, 0x41, 0x60, 0x00, 0x37, 0x02, 0, 0}));
  EXPECT_EQ(r.kind, canopen::SdoReplyKind::kUploadData);
  EXPECT_EQ(r.size, 2);
  EXPECT_EQ(r.value, 0x0237U);
  EXPECT_EQ(canopen::decodeSdoReply(2, frame(0x581, {0x60, 0, 0, 0, 0, 0, 0, 0})).kind, canopen::SdoReplyKind::kNone);

  canopen::Tpdo1 t;
  ASSERT_TRUE(canopen::decodeTpdo1(frame(0x181, {0x37, 0x02, 0xF4, 0x01, 0x00, 0x00, 0x9C, 0xFF}), t));
  EXPECT_EQ(t.statusword, 0x0237);
  EXPECT_EQ(t.velocity_actual, 500);
  EXPECT_EQ(t.torque_actual, -100);
  EXPECT_FALSE(canopen::decodeTpdo1(frame(0x181, {0x37, 0x02}), t));
  EXPECT_FALSE(canopen::decodeTpdo1(frame(0x181 | hal::CanFrame::kRtrFlag, {0, 0, 0, 0, 0, 0, 0, 0}), t));

  canopen::Emergency e;
  ASSERT_TRUE(canopen::decodeEmergency(1, frame(0x081, {0x10, 0x23, 0x01, 0, 0, 0, 0, 0}), e));
  EXPECT_EQ(e.error_code, 0x2310);  // continuous over-current
  canopen::NmtState s{};
  ASSERT_TRUE(canopen::decodeHeartbeat(1, frame(0x701, {0x05}), s));
  EXPECT_EQ(s, canopen::NmtState::kOperational);
  EXPECT_FALSE(canopen::decodeHeartbeat(1, frame(0x701, {0x33}), s));
}

namespace {

// The driver on one end of a socketpair, the emulated drive on the other.
struct DriveRig {
  ManualClock clock;
  int fd[2] = {-1, -1};
  SocketCanBus host{clock}, device{clock};
  sim::Cia402DriveEmulator drive;
  Cia402Handpiece driver;

  explicit DriveRig(const Cia402Config& cfg = {}, const sim::Cia402DriveConfig& dcfg = {})
      : drive((socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fd), device), dcfg), driver(host, clock, cfg) {
    host.adopt(fd[0], SocketCanConfig{});
    device.adopt(fd[1], SocketCanConfig{});
  }
  // Advance by ms milliseconds, 1 ms per step, polling both sides.
  void run(int ms, const hal::HandpieceCommand* cmd = nullptr) {
    for (int i = 0; i < ms; ++i) {
      clock.t += 1'000'000;
      drive.step(static_cast<double>(clock.t) * 1e-9);
      if (cmd != nullptr && driver.state() == Cia402DriverState::kRun) {
        (void)driver.command(*cmd);
      } else {
        driver.poll();
      }
    }
  }
};

}  // namespace

TEST(Cia402Handpiece, BringsTheDriveUpInProfileVelocityModeAndTurnsTheFile) {
  DriveRig rig;
  rig.run(500);
  ASSERT_EQ(rig.driver.state(), Cia402DriverState::kRun) << toString(rig.driver.fault());
  EXPECT_EQ(rig.drive.mode(), 3);
  EXPECT_EQ(rig.drive.nmtState(), 0x05);
  EXPECT_EQ(rig.drive.powerState(), sim::Cia402DriveEmulator::PowerState::kOperationEnabled);
  const hal::HandpieceCommand forward{300.0, hal::SpinDirection::kForward};
  rig.drive.setLoadTorque(0.004);
  rig.run(300, &forward);
  EXPECT_NEAR(rig.drive.speedRpm(), 300.0, 1.0);
  hal::HandpieceState s;
  ASSERT_TRUE(rig.driver.read(s));
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kOk);
  EXPECT_EQ(s.state, hal::Cia402State::kOperationEnabled);
  EXPECT_NEAR(s.speed_rpm, 300.0, 2.0);
  EXPECT_NEAR(s.torque_nm, 0.004, 0.05 * 1e-3 + 1e-9);  // 80 per mille of 0.05 N*m
  const hal::HandpieceCommand reverse{150.0, hal::SpinDirection::kReverse};
  rig.run(300, &reverse);
  EXPECT_NEAR(rig.drive.speedRpm(), -150.0, 1.0);
  // Commands beyond the configured maximum are clamped.
  const hal::HandpieceCommand fast{5000.0, hal::SpinDirection::kForward};
  rig.run(600, &fast);
  EXPECT_NEAR(rig.drive.speedRpm(), 1000.0, 2.0);
}

TEST(Cia402Handpiece, AnEmergencyStopsTheFileUntilTheOperatorResets) {
  DriveRig rig;
  rig.run(500);
  ASSERT_EQ(rig.driver.state(), Cia402DriverState::kRun);
  const hal::HandpieceCommand forward{300.0, hal::SpinDirection::kForward};
  rig.run(300, &forward);
  rig.drive.injectFault(0x2310);  // over-current: EMCY, drive in Fault
  rig.run(5, &forward);
  EXPECT_EQ(rig.driver.state(), Cia402DriverState::kFault);
  EXPECT_EQ(rig.driver.fault(), Cia402Fault::kEmergency);
  EXPECT_EQ(rig.driver.lastEmergency().error_code, 0x2310);
  EXPECT_FALSE(rig.driver.command(forward));
  rig.run(200, &forward);
  EXPECT_NEAR(rig.drive.speedRpm(), 0.0, 1e-6);
  hal::HandpieceState s;
  (void)rig.driver.read(s);
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kDeviceError);
  EXPECT_EQ(s.last_emergency_code, 0x2310);
  rig.driver.resetFault();
  rig.run(300);
  EXPECT_EQ(rig.driver.state(), Cia402DriverState::kRun);
  rig.run(300, &forward);
  EXPECT_NEAR(rig.drive.speedRpm(), 300.0, 1.0);
}

TEST(Cia402Handpiece, ALostHeartbeatIsAFault) {
  DriveRig rig;
  rig.run(500);
  ASSERT_EQ(rig.driver.state(), Cia402DriverState::kRun);
  rig.drive.setSilent(true);
  rig.run(30);
  EXPECT_EQ(rig.driver.state(), Cia402DriverState::kRun);  // one TPDO period late is not yet a fault
  rig.run(200);
  EXPECT_EQ(rig.driver.state(), Cia402DriverState::kFault);
  const Cia402Fault f = rig.driver.fault();
  EXPECT_TRUE(f == Cia402Fault::kPdoTimeout || f == Cia402Fault::kHeartbeatLost) << toString(f);
}

TEST(Cia402Handpiece, AnAbortedConfigurationFailsTheBringUpWithTheDrivesReason) {
  DriveRig rig;
  rig.drive.setAbortOn(0x6083);
  rig.run(500);
  EXPECT_EQ(rig.driver.state(), Cia402DriverState::kFailed);
  EXPECT_EQ(rig.driver.fault(), Cia402Fault::kSdoAbort);
  EXPECT_EQ(rig.driver.lastAbortCode(), 0x08000022U);
  EXPECT_FALSE(rig.driver.command({100.0, hal::SpinDirection::kForward}));
}

TEST(Cia402Handpiece, ASilentNodeFailsTheBringUpInBoundedTime) {
  DriveRig rig;
  rig.drive.setSilent(true);
  rig.run(100);
  EXPECT_EQ(rig.driver.state(), Cia402DriverState::kConfigure);
  rig.run(200);
  EXPECT_EQ(rig.driver.state(), Cia402DriverState::kFailed);
  EXPECT_EQ(rig.driver.fault(), Cia402Fault::kSdoTimeout);
}
