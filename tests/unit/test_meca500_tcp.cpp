// The Meca500 driver over a real TCP connection on the loopback interface,
// against the emulated robot served by a thread in real time: the same
// bring-up, streaming, error and disconnect paths as on the robot's port.
// Tolerances are loose on purpose: the two threads share a loaded machine.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <thread>

#include "dentibot/drivers/meca500_driver.h"
#include "dentibot/drivers/tcp_message_channel.h"
#include "dentibot/firmware/monotonic_clock.h"
#include "dentibot/sim/meca500_emulator.h"
#include "emulated_robot_server.h"

using namespace dentibot;
using drivers::Meca500State;
using test_support::EmulatedRobotServer;

TEST(Meca500OverTcp, BringUpStreamingErrorAndHangUp) {
  EmulatedRobotServer server;
  ASSERT_TRUE(server.ok());
  drivers::TcpMessageChannel channel;
  ASSERT_TRUE(channel.connectTo("127.0.0.1", server.port(), 1'000'000'000));
  firmware::MonotonicClock clock;
  drivers::Meca500Driver driver(channel, clock);
  hal::JointSample s;
  hal::TimeNs wake = clock.now();
  auto tick = [&](const std::array<double, 6>* qdot) {
    wake += 10'000'000;
    clock.sleepUntil(wake);
    driver.readJoints(s);
    if (qdot != nullptr) driver.commandJointVelocity(*qdot);
  };
  // Bring-up from cold: activation and homing take 0.15 s on this robot.
  for (int k = 0; k < 300 && driver.state() != Meca500State::kRun; ++k) tick(nullptr);
  ASSERT_EQ(driver.state(), Meca500State::kRun) << drivers::toString(driver.state());
  for (int k = 0; k < 5; ++k) tick(nullptr);
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kOk);
  EXPECT_TRUE(s.status.activated && s.status.homed);
  // 0.5 s of 0.2 rad/s on joint 1: about 0.1 rad less the lag and delays.
  const double q0 = s.q_rad[0];
  const std::array<double, 6> qdot{0.2, 0, 0, 0, 0, 0};
  for (int k = 0; k < 50; ++k) tick(&qdot);
  for (int k = 0; k < 20; ++k) tick(nullptr);  // the robot's velocity timeout stops it
  const double moved = s.q_rad[0] - q0;
  EXPECT_GT(moved, 0.05);
  EXPECT_LT(moved, 0.12);
  EXPECT_EQ(driver.counters().malformed, 0u);
  EXPECT_GT(driver.counters().joint_records, 50u);
  // A motion error on the robot: motion refused until reset.
  server.inject_error = true;
  for (int k = 0; k < 100 && driver.state() != Meca500State::kError; ++k) tick(nullptr);
  ASSERT_EQ(driver.state(), Meca500State::kError);
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kDeviceError);
  EXPECT_FALSE(driver.commandJointVelocity(qdot));
  ASSERT_TRUE(driver.resetError());
  for (int k = 0; k < 100 && driver.state() != Meca500State::kRun; ++k) tick(nullptr);
  EXPECT_EQ(driver.state(), Meca500State::kRun);
  // The robot hangs up: the driver tries to reconnect, its joints report a transport error.
  server.hang_up = true;
  for (int k = 0; k < 100 && driver.state() != Meca500State::kReconnect; ++k) tick(nullptr);
  EXPECT_EQ(driver.state(), Meca500State::kReconnect);
  EXPECT_EQ(s.health.status, hal::DeviceStatus::kTransportError);
  EXPECT_FALSE(driver.commandJointVelocity(qdot));
}

TEST(Meca500OverTcp, MessagesSplitAcrossSegmentsAndOverlongOnesAreFramed) {
  drivers::TcpListener listener;
  ASSERT_TRUE(listener.listenOn("127.0.0.1", 0));
  drivers::TcpMessageChannel client;
  ASSERT_TRUE(client.connectTo("127.0.0.1", listener.port(), 1'000'000'000));
  const int fd = listener.accept(1'000'000'000);
  ASSERT_GE(fd, 0);
  drivers::TcpMessageChannel server(fd);
  firmware::MonotonicClock clock;
  char buf[64];
  std::size_t n = 0;
  // Three messages in one send, one split across two; a newline also ends one.
  ASSERT_EQ(client.send("A", 1), hal::ChannelResult::kOk);
  const char two[] = "BB\0CCC\nDD";
  ASSERT_EQ(client.send(two, sizeof two - 1), hal::ChannelResult::kOk);  // the NUL after DD comes from send
  const char* expect[] = {"A", "BB", "CCC", "DD"};
  for (const char* e : expect) {
    ASSERT_EQ(server.receive(buf, sizeof buf, n, clock.now() + 1'000'000'000), hal::ChannelResult::kOk);
    EXPECT_STREQ(buf, e);
  }
  // Longer than the caller's buffer: reported, then the next one is intact.
  char big[200];
  std::memset(big, 'x', sizeof big);
  ASSERT_EQ(client.send(big, sizeof big), hal::ChannelResult::kOk);
  ASSERT_EQ(client.send("E", 1), hal::ChannelResult::kOk);
  EXPECT_EQ(server.receive(buf, sizeof buf, n, clock.now() + 1'000'000'000), hal::ChannelResult::kOverflow);
  ASSERT_EQ(server.receive(buf, sizeof buf, n, clock.now() + 1'000'000'000), hal::ChannelResult::kOk);
  EXPECT_STREQ(buf, "E");
  // Nothing more: a timeout at the deadline; the peer closing: closed.
  EXPECT_EQ(server.receive(buf, sizeof buf, n, clock.now() + 20'000'000), hal::ChannelResult::kTimeout);
  client.close();
  EXPECT_EQ(server.receive(buf, sizeof buf, n, clock.now() + 1'000'000'000), hal::ChannelResult::kClosed);
}

namespace {
// A driver on a robot that is up, connected over loopback, with a quick
// reconnect; until() polls it every 10 ms of real time.
struct ReconnectRig {
  EmulatedRobotServer server{[] {
    auto cfg = test_support::quickRobot();
    cfg.start_activated_and_homed = true;
    return cfg;
  }()};
  drivers::TcpMessageChannel channel;
  firmware::MonotonicClock clock;
  drivers::Meca500Driver driver{channel, clock, [] {
                                  drivers::Meca500DriverConfig dc;
                                  dc.reconnect_interval_ns = 50'000'000;
                                  dc.reconnect_timeout_ns = 20'000'000;
                                  return dc;
                                }()};
  hal::JointSample s;
  bool connect() { return server.ok() && channel.connectTo("127.0.0.1", server.port(), 1'000'000'000); }
  void poll(int ticks) {
    for (int k = 0; k < ticks; ++k) {
      clock.sleepUntil(clock.now() + 10'000'000);
      driver.readJoints(s);
    }
  }
  bool until(Meca500State want, int ticks) {
    for (int k = 0; k < ticks && driver.state() != want; ++k) {
      clock.sleepUntil(clock.now() + 10'000'000);
      driver.readJoints(s);
    }
    return driver.state() == want;
  }
};
}  // namespace

TEST(Meca500OverTcp, ReconnectsAfterTheNetworkDropsAndRunsAgain) {
  ReconnectRig rig;
  ASSERT_TRUE(rig.connect());
  ASSERT_TRUE(rig.until(Meca500State::kRun, 200));
  rig.server.hang_up = true;
  ASSERT_TRUE(rig.until(Meca500State::kReconnect, 100));
  EXPECT_EQ(rig.s.health.status, hal::DeviceStatus::kTransportError);
  ASSERT_TRUE(rig.until(Meca500State::kRun, 300)) << drivers::toString(rig.driver.state());
  EXPECT_EQ(rig.driver.counters().disconnects, 1u);
  EXPECT_EQ(rig.driver.counters().reconnects, 1u);
  EXPECT_EQ(rig.server.clients.load(), 2);
  rig.poll(5);
  EXPECT_EQ(rig.s.health.status, hal::DeviceStatus::kOk);
}

TEST(Meca500OverTcp, AfterAReconnectADeactivatedRobotIsNotActivatedByTheDriver) {
  ReconnectRig rig;
  ASSERT_TRUE(rig.connect());
  ASSERT_TRUE(rig.until(Meca500State::kRun, 200));
  rig.server.next_deactivated = true;  // power-cycled while the network was down
  rig.server.hang_up = true;
  EXPECT_TRUE(rig.until(Meca500State::kError, 300));
  EXPECT_EQ(rig.server.activations.load(), 0);  // the arm did not move on its own
  EXPECT_FALSE(rig.driver.commandJointVelocity({0.1, 0, 0, 0, 0, 0}));
}
