// dentibot-arm, the bench tool, run as a program against the Meca500
// emulator served over loopback TCP.
#include <gtest/gtest.h>

#include <cstdio>
#include <regex>
#include <string>
#include <sys/wait.h>

#include "emulated_robot_server.h"

using dentibot::test_support::EmulatedRobotServer;

namespace {

struct Output {
  int status = -1;
  std::string text;
};

Output runArm(const std::string& args) {
  const std::string cmd = std::string(DENTIBOT_ARM) + " " + args + " 2>&1";
  Output o;
  std::FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return o;
  char buf[512];
  while (std::fgets(buf, sizeof buf, p) != nullptr) o.text += buf;
  const int rc = pclose(p);
  o.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  return o;
}

}  // namespace

TEST(DentibotArm, StatusOfAFreshRobot) {
  EmulatedRobotServer server;
  ASSERT_TRUE(server.ok());
  const Output o = runArm("--host 127.0.0.1 --port " + std::to_string(server.port()) + " status");
  EXPECT_EQ(o.status, 0) << o.text;
  EXPECT_NE(o.text.find("activated no, homed no, in error no"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("joints_deg 0.000 0.000 0.000 0.000 0.000 0.000"), std::string::npos) << o.text;
}

TEST(DentibotArm, ActivatesAndHomes) {
  {
    EmulatedRobotServer server;
    ASSERT_TRUE(server.ok());
    const Output o = runArm("--host 127.0.0.1 --port " + std::to_string(server.port()) + " activate");
    EXPECT_EQ(o.status, 0) << o.text;
    EXPECT_NE(o.text.find("< [2000]"), std::string::npos) << o.text;
  }
  {
    // Homing an arm that is not activated: the robot's refusal is shown.
    EmulatedRobotServer server;
    ASSERT_TRUE(server.ok());
    const Output o = runArm("--host 127.0.0.1 --port " + std::to_string(server.port()) + " home");
    EXPECT_EQ(o.status, 3) << o.text;
    EXPECT_NE(o.text.find("the robot refused: [1005]"), std::string::npos) << o.text;
  }
}

TEST(DentibotArm, JogsOneJointByTheCommandedAngle) {
  auto cfg = dentibot::test_support::quickRobot();
  cfg.start_activated_and_homed = true;
  EmulatedRobotServer server(cfg);
  ASSERT_TRUE(server.ok());
  const Output o = runArm("--host 127.0.0.1 --port " + std::to_string(server.port()) + " jog 2 10 0.5");
  EXPECT_EQ(o.status, 0) << o.text;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(o.text, m, std::regex("joint 2 moved (-?[0-9.]+) deg"))) << o.text;
  EXPECT_NEAR(std::stod(m[1]), 5.0, 0.6) << o.text;  // 10 deg/s for 0.5 s, through the arm's 15 ms lag and the streaming period
}

TEST(DentibotArm, JogRefusedOnAnArmThatIsNotReady) {
  EmulatedRobotServer server;
  ASSERT_TRUE(server.ok());
  const Output o = runArm("--host 127.0.0.1 --port " + std::to_string(server.port()) + " jog 1 5 0.2");
  EXPECT_EQ(o.status, 3) << o.text;
  EXPECT_NE(o.text.find("jog needs an activated, homed robot"), std::string::npos) << o.text;
}

TEST(DentibotArm, NoRobotAndBadUsage) {
  Output o = runArm("--host 127.0.0.1 --port 1 --connect-timeout 0.2 status");
  EXPECT_EQ(o.status, 3) << o.text;
  EXPECT_NE(o.text.find("no connection to 127.0.0.1:1"), std::string::npos) << o.text;
  o = runArm("--host 127.0.0.1 jog 7 1 1");
  EXPECT_EQ(o.status, 2) << o.text;
  EXPECT_NE(o.text.find("7 is out of range [1, 6]"), std::string::npos) << o.text;
  o = runArm("--host 127.0.0.1 jog 1 100 1");
  EXPECT_EQ(o.status, 2) << o.text;
}
