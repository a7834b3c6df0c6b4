#include "dentibot/sim/meca500_emulator.h"

#include <strings.h>

#include <cstring>

#include <cmath>
#include <cstdio>

#include "dentibot/sim/meca500_text.h"

namespace dentibot::sim {

namespace code = meca_text::code;
using meca_text::isNamed;

Meca500Emulator::Meca500Emulator(hal::MessageChannel& channel, ArmPlant& arm, const Meca500EmulatorConfig& config)
    : channel_(channel), arm_(arm), cfg_(config) {
  activated_ = homed_ = config.start_activated_and_homed;
}

void Meca500Emulator::reply(std::uint16_t code_value, const char* payload) { replyTo(channel_, code_value, payload); }

void Meca500Emulator::replyTo(hal::MessageChannel& to, std::uint16_t code_value, const char* payload) {
  if (muted_) return;
  const std::size_t n = meca_text::writeResponse(tx_.data(), tx_.size(), code_value, payload);
  if (n > 0) to.send(tx_.data(), n);
}

void Meca500Emulator::sendJoints(std::uint16_t record, double t, bool with_stamp, hal::MessageChannel& to) {
  if (muted_) return;
  const control::JointVector q = arm_.encoders();
  double deg[6];
  for (int i = 0; i < 6; ++i) deg[i] = control::radToDeg(q[i]);
  std::size_t n = 0;
  if (with_stamp) {
    const auto t_us = static_cast<std::int64_t>(std::llround(t * 1e6)) + cfg_.robot_clock_offset_us;
    if (corrupt_records_) deg[0] = std::nan("");  // [code][stamp,nan,q2,...]: a corrupted measurement
    n = meca_text::writeStampedValues(tx_.data(), tx_.size(), record, t_us, deg, 6);
  } else {
    n = meca_text::writeValues(tx_.data(), tx_.size(), record, deg, 6);  // [2026][q1,...,q6]: no stamp
  }
  if (n > 0) to.send(tx_.data(), n);
}

void Meca500Emulator::injectError(double t) {
  error_ = true;
  arm_.command(control::JointVector::Zero(), t);
  reply(code::kMotionError, "Motion error.");
}

void Meca500Emulator::handle(const char* msg, std::size_t n, double t) {
  meca_text::Request c;
  const meca_text::RequestError e = meca_text::parseRequest(std::string_view(msg, n), c);
  if (e == meca_text::RequestError::kNone) {
    static_assert(sizeof last_command_ == meca_text::Request::kNameCapacity);
    std::memcpy(last_command_, c.name, sizeof last_command_);
    last_command_[sizeof last_command_ - 1] = '\0';
  }
  if (e == meca_text::RequestError::kSyntax) {
    ++rejected_;
    reply(code::kSyntaxError, "Syntax error.");
    return;
  }
  if (e != meca_text::RequestError::kNone) {  // too many arguments, or one that is not finite
    ++rejected_;
    reply(code::kArgumentError, "Argument error.");
    return;
  }
  auto args = [&](int want) {
    if (c.arguments == want) return true;
    ++rejected_;
    reply(code::kArgumentError, "Argument error.");
    return false;
  };
  if (isNamed(c, "MoveJointsVel")) {
    if (!args(6)) return;
    if (!activated_) {
      ++rejected_;
      reply(code::kNotActivated, "Motors must be activated.");
    } else if (!homed_) {
      ++rejected_;
      reply(code::kNotHomed, "Robot must be homed.");
    } else if (error_) {
      ++rejected_;
      reply(code::kAlreadyInError, "The robot is in error.");
    } else if (!paused_) {
      control::JointVector v;
      for (int i = 0; i < 6; ++i) v[i] = control::degToRad(c.argument[i]);
      arm_.command(v, t);
      ++velocity_commands_;
    }
  } else if (isNamed(c, "ActivateRobot")) {
    if (activated_) {
      reply(code::kMotorsActivated, "Motors activated.");
    } else {
      activation_done_ = t + cfg_.activation_time;
    }
  } else if (isNamed(c, "Home")) {
    if (!activated_) {
      reply(code::kNotActivated, "Motors must be activated.");
    } else if (homed_) {
      reply(code::kHomingDone, "Homing done.");
    } else {
      homing_done_ = t + cfg_.homing_time;
    }
  } else if (isNamed(c, "DeactivateRobot")) {
    activated_ = homed_ = false;
    arm_.command(control::JointVector::Zero(), t);
    reply(code::kMotorsDeactivated, "Motors deactivated.");
  } else if (isNamed(c, "ResetError")) {
    reply(error_ ? code::kErrorReset : code::kNoErrorToReset,
          error_ ? "The error was reset." : "There was no error to reset.");
    if (error_) paused_ = true;  // motion stays paused until ResumeMotion
    error_ = false;
  } else if (isNamed(c, "GetStatusRobot")) {
    char p[32];
    std::snprintf(p, sizeof p, "%d,%d,0,%d,%d,0,%d", activated_ ? 1 : 0, homed_ ? 1 : 0, error_ ? 1 : 0,
                  paused_ ? 1 : 0, arm_.qdot().cwiseAbs().maxCoeff() < 1e-6 ? 1 : 0);
    reply(code::kStatusRobot, p);
  } else if (isNamed(c, "GetJoints")) {
    sendJoints(code::kJoints, t, false, channel_);
  } else if (isNamed(c, "PauseMotion")) {
    paused_ = true;
    arm_.command(control::JointVector::Zero(), t);
    reply(code::kMotionPaused, "Motion paused.");
  } else if (isNamed(c, "ResumeMotion")) {
    paused_ = false;
    reply(code::kMotionResumed, "Motion resumed.");
  } else if (isNamed(c, "ClearMotion")) {
    arm_.command(control::JointVector::Zero(), t);
    homing_done_ = -1.0;  // a homing in progress is abandoned
    reply(code::kMotionCleared, "The motion was cleared.");
  } else if (isNamed(c, "SetRealTimeMonitoring")) {
    monitor_joints_ = false;
    char p[64] = {};
    int len = 0;
    for (int i = 0; i < c.arguments; ++i) {
      const int id = static_cast<int>(c.argument[i]);
      if (id == code::kRtJointPosition) monitor_joints_ = true;
      len += std::snprintf(p + len, sizeof p - static_cast<std::size_t>(len), i > 0 ? ",%d" : "%d", id);
      if (len >= static_cast<int>(sizeof p)) break;
    }
    reply(code::kRealTimeMonitoring, p);
  } else if (isNamed(c, "SetCtrlPortMonitoring")) {
    if (args(1)) ctrl_port_monitoring_ = c.argument[0] != 0.0;
  } else if (isNamed(c, "SetMonitoringInterval")) {
    if (!args(1)) return;
    if (c.argument[0] < 0.001 || c.argument[0] > 1.0) {
      ++rejected_;
      reply(code::kArgumentError, "Argument error.");
    } else {
      monitoring_interval_ = c.argument[0];
      next_record_ = t;
    }
  } else if (isNamed(c, "SetVelTimeout")) {
    if (!args(1)) return;
    if (c.argument[0] < 0.001 || c.argument[0] > 1.0) {
      ++rejected_;
      reply(code::kArgumentError, "Argument error.");
    } else {
      arm_.setVelocityTimeout(c.argument[0]);
    }
  } else {
    ++rejected_;
    reply(code::kUnknownCommand, "Unknown command.");
  }
}

void Meca500Emulator::step(double t) {
  if (!channel_.connected()) {
    arm_.command(control::JointVector::Zero(), t);  // a lost client stops the robot
    return;
  }
  if (!greeted_) {
    greeted_ = true;
    reply(code::kConnected, "Connected to Meca500 R3 v9.1.0");
  }
  for (;;) {
    std::size_t n = 0;
    const hal::ChannelResult r = channel_.receive(rx_.data(), rx_.size(), n, 0);
    if (r == hal::ChannelResult::kOverflow) {
      reply(code::kSyntaxError, "Syntax error.");
      continue;
    }
    if (r != hal::ChannelResult::kOk) break;
    handle(rx_.data(), n, t);
  }
  if (activation_done_ >= 0 && t >= activation_done_) {
    activation_done_ = -1;
    activated_ = true;
    reply(code::kMotorsActivated, "Motors activated.");
  }
  if (homing_done_ >= 0 && t >= homing_done_) {
    homing_done_ = -1;
    homed_ = true;
    reply(code::kHomingDone, "Homing done.");
  }
  // One monitoring cycle: the joint record and the cycle's end, on the
  // control connection (SetCtrlPortMonitoring) and on the monitoring port.
  const bool to_control = ctrl_port_monitoring_, to_port = monitoring_port_ != nullptr;
  if ((to_control || to_port) && monitor_joints_ && !monitoring_paused_ && t + 1e-9 >= next_record_) {
    next_record_ += monitoring_interval_;
    if (next_record_ < t) next_record_ = t + monitoring_interval_;
    char p[24];
    std::snprintf(p, sizeof p, "%lld",
                  static_cast<long long>(std::llround(t * 1e6)) + static_cast<long long>(cfg_.robot_clock_offset_us));
    if (to_control) {
      sendJoints(code::kRtJointPosition, t, true, channel_);
      replyTo(channel_, code::kRtCycleEnd, p);
    }
    if (to_port) {
      sendJoints(code::kRtJointPosition, t, true, *monitoring_port_);
      replyTo(*monitoring_port_, code::kRtCycleEnd, p);
    }
  }
}

bool Meca500Emulator::lastCommandIs(const char* name) const { return strcasecmp(last_command_, name) == 0; }

}  // namespace dentibot::sim
