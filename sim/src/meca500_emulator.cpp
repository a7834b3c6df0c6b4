#include "dentibot/sim/meca500_emulator.h"

#include <strings.h>

#include <cstring>

#include <cmath>
#include <cstdio>

#include "dentibot/drivers/meca500_protocol.h"

namespace dentibot::sim {

namespace meca = drivers::meca;

Meca500Emulator::Meca500Emulator(hal::MessageChannel& channel, ArmPlant& arm, const Meca500EmulatorConfig& config)
    : channel_(channel), arm_(arm), cfg_(config) {
  activated_ = homed_ = config.start_activated_and_homed;
}

void Meca500Emulator::reply(std::uint16_t code, const char* payload) {
  const std::size_t n = meca::formatReply(tx_.data(), tx_.size(), code, payload);
  if (n > 0) channel_.send(tx_.data(), n);
}

void Meca500Emulator::sendJoints(std::uint16_t code, double t, bool with_stamp) {
  const control::JointVector q = arm_.encoders();
  double deg[6];
  for (int i = 0; i < 6; ++i) deg[i] = control::radToDeg(q[i]);
  std::size_t n = 0;
  if (with_stamp) {
    const auto t_us = static_cast<std::int64_t>(std::llround(t * 1e6)) + cfg_.robot_clock_offset_us;
    n = meca::formatReplyNumbers(tx_.data(), tx_.size(), code, t_us, deg, 6);
    if (corrupt_records_ && n > 0) {
      // The first joint value replaced by "nan": [code][stamp,nan,q2,...].
      const int w = std::snprintf(tx_.data(), tx_.size(), "[%04u][%lld,nan,%.6f,%.6f,%.6f,%.6f,%.6f]",
                                  static_cast<unsigned>(code), static_cast<long long>(t_us), deg[1], deg[2], deg[3],
                                  deg[4], deg[5]);
      n = w > 0 && static_cast<std::size_t>(w) < tx_.size() ? static_cast<std::size_t>(w) : 0;
    }
  } else {
    char list[160];  // [2026][q1,...,q6]: no timestamp
    if (meca::formatNumberList(list, sizeof list, deg, 6) > 0) n = meca::formatReply(tx_.data(), tx_.size(), code, list);
  }
  if (n > 0) channel_.send(tx_.data(), n);
}

void Meca500Emulator::injectError(double t) {
  error_ = true;
  arm_.command(control::JointVector::Zero(), t);
  reply(meca::kMotionError, "Motion error.");
}

void Meca500Emulator::handle(const char* msg, std::size_t n, double t) {
  meca::Command c;
  const bool parsed = meca::parseCommand(msg, n, c);
  if (parsed) {
    static_assert(sizeof last_command_ == meca::Command::kMaxName);
    std::memcpy(last_command_, c.name, sizeof last_command_);
    last_command_[sizeof last_command_ - 1] = '\0';
  }
  if (!parsed) {
    ++rejected_;
    reply(meca::kSyntaxError, "Syntax error.");
    return;
  }
  auto args = [&](int want) {
    if (c.arg_count == want) return true;
    ++rejected_;
    reply(meca::kArgumentError, "Argument error.");
    return false;
  };
  if (meca::commandIs(c, "MoveJointsVel")) {
    if (!args(6)) return;
    if (!activated_) {
      ++rejected_;
      reply(meca::kNotActivated, "Motors must be activated.");
    } else if (!homed_) {
      ++rejected_;
      reply(meca::kNotHomed, "Robot must be homed.");
    } else if (error_) {
      ++rejected_;
      reply(meca::kAlreadyInError, "The robot is in error.");
    } else if (!paused_) {
      control::JointVector v;
      for (int i = 0; i < 6; ++i) v[i] = control::degToRad(c.args[static_cast<std::size_t>(i)]);
      arm_.command(v, t);
      ++velocity_commands_;
    }
  } else if (meca::commandIs(c, "ActivateRobot")) {
    if (activated_) {
      reply(meca::kMotorsActivated, "Motors activated.");
    } else {
      activation_done_ = t + cfg_.activation_time;
    }
  } else if (meca::commandIs(c, "Home")) {
    if (!activated_) {
      reply(meca::kNotActivated, "Motors must be activated.");
    } else if (homed_) {
      reply(meca::kHomingDone, "Homing done.");
    } else {
      homing_done_ = t + cfg_.homing_time;
    }
  } else if (meca::commandIs(c, "DeactivateRobot")) {
    activated_ = homed_ = false;
    arm_.command(control::JointVector::Zero(), t);
    reply(meca::kMotorsDeactivated, "Motors deactivated.");
  } else if (meca::commandIs(c, "ResetError")) {
    reply(error_ ? meca::kErrorReset : meca::kNoErrorToReset,
          error_ ? "The error was reset." : "There was no error to reset.");
    if (error_) paused_ = true;  // motion stays paused until ResumeMotion
    error_ = false;
  } else if (meca::commandIs(c, "GetStatusRobot")) {
    char p[32];
    std::snprintf(p, sizeof p, "%d,%d,0,%d,%d,0,%d", activated_ ? 1 : 0, homed_ ? 1 : 0, error_ ? 1 : 0,
                  paused_ ? 1 : 0, arm_.qdot().cwiseAbs().maxCoeff() < 1e-6 ? 1 : 0);
    reply(meca::kStatusRobot, p);
  } else if (meca::commandIs(c, "GetJoints")) {
    sendJoints(meca::kJoints, t, false);
  } else if (meca::commandIs(c, "PauseMotion")) {
    paused_ = true;
    arm_.command(control::JointVector::Zero(), t);
    reply(meca::kMotionPaused, "Motion paused.");
  } else if (meca::commandIs(c, "ResumeMotion")) {
    paused_ = false;
    reply(meca::kMotionResumed, "Motion resumed.");
  } else if (meca::commandIs(c, "ClearMotion")) {
    arm_.command(control::JointVector::Zero(), t);
    homing_done_ = -1.0;  // a homing in progress is abandoned
    reply(meca::kMotionCleared, "The motion was cleared.");
  } else if (meca::commandIs(c, "SetRealTimeMonitoring")) {
    monitor_joints_ = false;
    char p[64] = {};
    int len = 0;
    for (int i = 0; i < c.arg_count; ++i) {
      const int id = static_cast<int>(c.args[static_cast<std::size_t>(i)]);
      if (id == meca::kRtJointPos) monitor_joints_ = true;
      len += std::snprintf(p + len, sizeof p - static_cast<std::size_t>(len), i > 0 ? ",%d" : "%d", id);
      if (len >= static_cast<int>(sizeof p)) break;
    }
    reply(meca::kRealTimeMonitoring, p);
  } else if (meca::commandIs(c, "SetCtrlPortMonitoring")) {
    if (args(1)) ctrl_port_monitoring_ = c.args[0] != 0.0;
  } else if (meca::commandIs(c, "SetMonitoringInterval")) {
    if (!args(1)) return;
    if (c.args[0] < 0.001 || c.args[0] > 1.0) {
      reply(meca::kArgumentError, "Argument error.");
    } else {
      monitoring_interval_ = c.args[0];
      next_record_ = t;
    }
  } else if (meca::commandIs(c, "SetVelTimeout")) {
    if (!args(1)) return;
    if (c.args[0] < 0.001 || c.args[0] > 1.0) {
      reply(meca::kArgumentError, "Argument error.");
    } else {
      arm_.setVelocityTimeout(c.args[0]);
    }
  } else {
    ++rejected_;
    reply(meca::kUnknownCommand, "Unknown command.");
  }
}

void Meca500Emulator::step(double t) {
  if (!channel_.connected()) {
    arm_.command(control::JointVector::Zero(), t);  // a lost client stops the robot
    return;
  }
  if (!greeted_) {
    greeted_ = true;
    reply(meca::kConnected, "Connected to Meca500 R3 v9.1.0");
  }
  for (;;) {
    std::size_t n = 0;
    const hal::ChannelResult r = channel_.receive(rx_.data(), rx_.size(), n, 0);
    if (r == hal::ChannelResult::kOverflow) {
      reply(meca::kSyntaxError, "Syntax error.");
      continue;
    }
    if (r != hal::ChannelResult::kOk) break;
    handle(rx_.data(), n, t);
  }
  if (activation_done_ >= 0 && t >= activation_done_) {
    activation_done_ = -1;
    activated_ = true;
    reply(meca::kMotorsActivated, "Motors activated.");
  }
  if (homing_done_ >= 0 && t >= homing_done_) {
    homing_done_ = -1;
    homed_ = true;
    reply(meca::kHomingDone, "Homing done.");
  }
  if (ctrl_port_monitoring_ && monitor_joints_ && !monitoring_paused_ && t + 1e-9 >= next_record_) {
    next_record_ += monitoring_interval_;
    if (next_record_ < t) next_record_ = t + monitoring_interval_;
    sendJoints(meca::kRtJointPos, t, true);
    char p[24];
    std::snprintf(p, sizeof p, "%lld",
                  static_cast<long long>(std::llround(t * 1e6)) + static_cast<long long>(cfg_.robot_clock_offset_us));
    reply(meca::kRtCycleEnd, p);
  }
}

bool Meca500Emulator::lastCommandIs(const char* name) const { return strcasecmp(last_command_, name) == 0; }

}  // namespace dentibot::sim
