// The sanitising chain, stage by stage, against hand-computed commands.
#include <gtest/gtest.h>

#include <limits>

#include "dentibot/control/joint_command_sanitizer.h"

using namespace dentibot::control;

TEST(JointCommandSanitizer, PassesAModestCommandUnchanged) {
  const ArmModel arm = meca500R3Nominal();
  JointVector prev = JointVector::Constant(0.05), req = JointVector::Constant(0.08);
  const SanitizedCommand s = sanitizeJointVelocity(req, prev, arm, SanitizerConfig{}, 0.01);
  EXPECT_EQ(s.qdot, req);
  EXPECT_FALSE(s.non_finite || s.clamped || s.rate_limited);
}

TEST(JointCommandSanitizer, NonFiniteZeroesTheWholeCommand) {
  const ArmModel arm = meca500R3Nominal();
  JointVector req = JointVector::Constant(0.01);
  req[3] = std::numeric_limits<double>::quiet_NaN();
  const SanitizedCommand s = sanitizeJointVelocity(req, JointVector::Zero(), arm, SanitizerConfig{}, 0.01);
  EXPECT_TRUE(s.non_finite);
  EXPECT_EQ(s.qdot, JointVector::Zero());
}

TEST(JointCommandSanitizer, ClampsToTheSpeedLimitThenRateLimits) {
  const ArmModel arm = meca500R3Nominal();
  // Joint 1 asked for 10 rad/s: clamped to 150 deg/s = 2.618 rad/s; previous
  // command 2.6 rad/s, so the 0.1 rad/s step allows it.
  JointVector prev = JointVector::Zero(), req = JointVector::Zero();
  prev[0] = 2.6;
  req[0] = 10.0;
  SanitizedCommand s = sanitizeJointVelocity(req, prev, arm, SanitizerConfig{}, 0.01);
  EXPECT_TRUE(s.clamped);
  EXPECT_FALSE(s.rate_limited);
  EXPECT_NEAR(s.qdot[0], degToRad(150.0), 1e-15);
  // From rest the same request moves by 10 rad/s^2 * 0.01 s = 0.1 rad/s.
  s = sanitizeJointVelocity(req, JointVector::Zero(), arm, SanitizerConfig{}, 0.01);
  EXPECT_TRUE(s.rate_limited);
  EXPECT_NEAR(s.qdot[0], 0.1, 1e-15);
  // Downward too.
  req[0] = -1.0;
  s = sanitizeJointVelocity(req, prev, arm, SanitizerConfig{}, 0.01);
  EXPECT_NEAR(s.qdot[0], 2.5, 1e-15);
}
