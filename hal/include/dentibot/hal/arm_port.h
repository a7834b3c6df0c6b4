// The arm: joint positions in, joint velocity commands out, robot status.
// Meca500 over its TCP text protocol today (MoveJointsVel streaming with the
// robot's velocity timeout as the last dead-man); a cyclic fieldbus later
// behind the same seam.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/hal/sample_health.h"

namespace dentibot::hal {

struct ArmStatus {
  bool activated = false;
  bool homed = false;
  bool simulation = false;
  bool error = false;
  bool paused = false;
  bool end_of_block = false;
  bool end_of_movement = false;
  std::uint16_t last_error_code = 0;  // e.g. 1007 joint over limit, 3005 motion error
};

struct JointSample {
  std::array<double, 6> q_rad{};
  std::int64_t robot_time_us = 0;  // robot's monotonic clock
  ArmStatus status;
  SampleHealth health;
};

class ArmPort {
 public:
  virtual ~ArmPort() = default;
  virtual bool readJoints(JointSample& sample) = 0;
  // Stream a joint velocity command (rad/s); supersedes the previous one.
  virtual bool commandJointVelocity(const std::array<double, 6>& qdot_rad_s) = 0;
  // Decelerate to rest now.
  virtual bool stop() = 0;
};

}  // namespace dentibot::hal
