// `dentibot run`: the robot's composition root. Builds every device from
// the configuration (static storage, nothing on the heap after start-up),
// brings them up one by one with a bound on each, identifies the gravity
// parameters by moving the arm, then runs the procedure under the cyclic
// executive on CLOCK_MONOTONIC with the watchdog beside it. An absent or
// failing device ends the bring-up with a message naming it and the
// reason; everything already up is left safe (file stopped, arm at rest,
// devices released).
#pragma once

#include <cstdio>
#include <string>

#include "dentibot/firmware/robot/robot_config.h"

namespace dentibot::firmware::robot {

// Exit statuses of `dentibot run`.
constexpr int kExitOk = 0;
constexpr int kExitFrozen = 1;        // the run ended in a FREEZE or a watchdog trip
constexpr int kExitDeviceFailed = 3;  // a device was absent or failed at bring-up
constexpr int kExitRtRefused = 4;     // the real-time set-up failed and the configuration refuses to run degraded

struct RobotRunOptions {
  std::FILE* log = stdout;
  double duration_s = 0.0;       // > 0: stop after this long (bench checks); 0: until the treatment ends or a signal
  bool bring_up_only = false;    // stop after the bring-up (a device check)
  std::string config_path;       // for the black box's header
};

int runRobot(const RobotConfig& config, const RobotRunOptions& options);

}  // namespace dentibot::firmware::robot
