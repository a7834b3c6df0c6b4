// The last stage before the arm: every joint velocity command passes one
// sanitising chain, in this order:
//   1. finite check  - any NaN/inf component -> the whole command is zero
//   2. clamp         - each joint to its speed limit (ArmModel)
//   3. rate limit    - change from the previous command at most max_accel * dt
// The result says which stages acted, for the supervisor and the log.
//
// Units: rad/s, rad/s^2, s.
#pragma once

#include <cstdint>

#include "dentibot/control/meca500_kinematics.h"

namespace dentibot::control {

struct SanitizerConfig {
  double max_joint_accel = 10.0;  // rad/s^2 (0.1 rad/s per 10 ms tick)
};

struct SanitizedCommand {
  JointVector qdot = JointVector::Zero();
  bool non_finite = false;  // stage 1 zeroed the command
  bool clamped = false;     // stage 2 limited a joint
  bool rate_limited = false;
};

SanitizedCommand sanitizeJointVelocity(const JointVector& requested, const JointVector& previous,
                                       const ArmModel& arm, const SanitizerConfig& config, double dt);

}  // namespace dentibot::control
