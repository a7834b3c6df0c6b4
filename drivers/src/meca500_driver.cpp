#include "dentibot/drivers/meca500_driver.h"

#include <cmath>

namespace dentibot::drivers {

const char* toString(Meca500State s) {
  switch (s) {
    case Meca500State::kWaitBanner: return "wait-banner";
    case Meca500State::kConfigure: return "configure";
    case Meca500State::kActivate: return "activate";
    case Meca500State::kHome: return "home";
    case Meca500State::kRun: return "run";
    case Meca500State::kError: return "error";
    case Meca500State::kFailed: return "failed";
    case Meca500State::kReconnect: return "reconnect";
  }
  return "unknown";
}

namespace {
constexpr double kRadToDeg = 57.29577951308232;
}

Meca500Driver::Meca500Driver(hal::MessageChannel& channel, const hal::Clock& clock, const Meca500DriverConfig& config)
    : channel_(channel), clock_(clock), cfg_(config) {
  enter(Meca500State::kWaitBanner, clock_.now());
}

bool Meca500Driver::send(const char* text, std::size_t n) {
  if (n == 0 || channel_.send(text, n) != hal::ChannelResult::kOk) {
    ++counters_.send_errors;
    return false;
  }
  return true;
}

bool Meca500Driver::sendCommand(const char* name) {
  return send(tx_.data(), meca::formatCommand(tx_.data(), tx_.size(), name));
}

bool Meca500Driver::sendCommand(const char* name, const double* args, int count) {
  return send(tx_.data(), meca::formatCommand(tx_.data(), tx_.size(), name, args, count));
}

void Meca500Driver::enter(Meca500State s, hal::TimeNs now) {
  state_ = s;
  switch (s) {
    case Meca500State::kWaitBanner: deadline_ns_ = now + cfg_.banner_timeout_ns; break;
    case Meca500State::kHome: deadline_ns_ = now + cfg_.homing_timeout_ns; break;
    default: deadline_ns_ = now + cfg_.reply_timeout_ns; break;
  }
  if (s == Meca500State::kRun) {
    consecutive_failures_ = 0;
    last_status_request_ns_ = now;
  }
}

void Meca500Driver::startConfigure(hal::TimeNs now) {
  enter(Meca500State::kConfigure, now);
  waiting_status_ = false;
  waiting_reset_ = false;
  const double one = 1.0, interval = cfg_.monitoring_interval_s, joints = meca::kRtJointPos,
               timeout = cfg_.velocity_timeout_s;
  sendCommand("SetCtrlPortMonitoring", &one, 1);
  sendCommand("SetMonitoringInterval", &interval, 1);
  sendCommand("SetVelTimeout", &timeout, 1);
  sendCommand("SetRealTimeMonitoring", &joints, 1);  // answered by [2117]
}

void Meca500Driver::fail(hal::TimeNs now) {
  ++counters_.failures;
  if (++consecutive_failures_ >= cfg_.max_failures) {
    enter(Meca500State::kFailed, now);
    return;
  }
  startConfigure(now);  // re-initialise from the configuration step
}

void Meca500Driver::handle(const meca::Reply& r, hal::TimeNs now) {
  const bool bring_up = state_ == Meca500State::kConfigure || state_ == Meca500State::kActivate ||
                        state_ == Meca500State::kHome;
  if (meca::isCommandError(r.code) || meca::isStatusError(r.code)) {
    ++counters_.error_replies;
    status_.last_error_code = r.code;
    if (bring_up) {
      fail(now);
    } else if (state_ == Meca500State::kRun) {
      status_.error = true;
      enter(Meca500State::kError, now);
    }
    return;
  }
  switch (r.code) {
    case meca::kConnected:
      if (state_ == Meca500State::kWaitBanner) startConfigure(now);
      return;
    case meca::kAnotherClient:
      enter(Meca500State::kFailed, now);
      return;
    case meca::kRealTimeMonitoring:
      if (state_ == Meca500State::kConfigure && !waiting_status_) {
        waiting_status_ = true;
        sendCommand("GetStatusRobot");
      }
      return;
    case meca::kStatusRobot: {
      meca::StatusRobot s;
      if (!meca::parseStatusRobot(r, s)) {
        ++counters_.malformed;
        return;
      }
      status_.activated = s.activated;
      status_.homed = s.homed;
      status_.simulation = s.simulation;
      status_.error = s.error;
      status_.paused = s.paused;
      status_.end_of_block = s.end_of_block;
      status_.end_of_movement = s.end_of_movement;
      if (state_ == Meca500State::kConfigure && waiting_status_) {
        if (s.error) {
          if (!waiting_reset_) {
            waiting_reset_ = true;
            sendCommand("ResetError");
          }
        } else if (s.activated && s.homed) {
          only_check_ready_ = false;
          enter(Meca500State::kRun, now);
        } else if (only_check_ready_) {
          // Back after a dropped connection to a robot that is no longer
          // ready: activating or homing would move the arm. The operator decides.
          enter(Meca500State::kError, now);
        } else if (s.activated) {
          enter(Meca500State::kHome, now);
          sendCommand("Home");
        } else {
          enter(Meca500State::kActivate, now);
          sendCommand("ActivateRobot");
        }
      } else if (state_ == Meca500State::kRun && (s.error || !s.activated || !s.homed || s.paused)) {
        // Deactivated, not homed or paused under our stream: not Run any more.
        enter(Meca500State::kError, now);
      }
      return;
    }
    case meca::kErrorReset:
    case meca::kNoErrorToReset:
      status_.error = false;
      if (state_ == Meca500State::kConfigure && waiting_reset_) {
        waiting_reset_ = false;
        sendCommand("GetStatusRobot");
      } else if (state_ == Meca500State::kError && reset_requested_) {
        // Only the operator's reset leaves Error: an unsolicited reply does not.
        reset_requested_ = false;
        only_check_ready_ = true;
        startConfigure(now);  // the robot's state is checked again before Run
      }
      return;
    case meca::kMotorsActivated:
      status_.activated = true;
      if (state_ == Meca500State::kActivate) {
        enter(Meca500State::kHome, now);
        sendCommand("Home");
      }
      return;
    case meca::kHomingDone:
      status_.homed = true;
      if (state_ == Meca500State::kHome) enter(Meca500State::kRun, now);
      return;
    case meca::kRtJointPos: {
      meca::RtJoints j;
      if (!meca::parseRtJoints(r, j)) {
        ++counters_.malformed;
        return;
      }
      if (have_joints_ && j.t_us == joints_.t_us) {
        ++counters_.repeated_records;  // no new sample: the stream may have frozen
        return;
      }
      if (cfg_.check_plausibility && !plausible(j)) {
        ++counters_.implausible_records;
        implausible_ = true;  // the last good joints are kept
        return;
      }
      joints_ = j;
      have_joints_ = true;
      joints_stamp_ns_ = now;
      ++sequence_;
      ++counters_.joint_records;
      return;
    }
    default:
      return;  // cycle ends, checkpoints, end of movement/block, pause/resume echoes
  }
}

bool Meca500Driver::plausible(const meca::RtJoints& j) const {
  for (std::size_t i = 0; i < 6; ++i) {
    const double q = j.q_deg[i];
    if (!std::isfinite(q) || q < cfg_.q_min_deg[i] - cfg_.range_tolerance_deg ||
        q > cfg_.q_max_deg[i] + cfg_.range_tolerance_deg) {
      return false;
    }
  }
  if (!have_joints_) return true;
  if (j.t_us < joints_.t_us) return false;  // reordered or reset clock
  const double dt = static_cast<double>(j.t_us - joints_.t_us) * 1e-6;
  for (std::size_t i = 0; i < 6; ++i) {
    // Allow one encoder count of jitter (0.001 deg) on top of the speed limit.
    const double limit = cfg_.max_speed_deg_s[i] * cfg_.speed_margin * dt + 1e-3;
    if (std::fabs(j.q_deg[i] - joints_.q_deg[i]) > limit) return false;
  }
  return true;
}

void Meca500Driver::lostConnection(hal::TimeNs now) {
  ++counters_.disconnects;
  reconnect_attempts_ = 0;
  next_reconnect_ns_ = now + cfg_.reconnect_interval_ns;
  enter(Meca500State::kReconnect, now);
}

void Meca500Driver::poll() {
  const hal::TimeNs now = clock_.now();
  if (state_ == Meca500State::kFailed) return;
  if (state_ == Meca500State::kReconnect) {
    if (now < next_reconnect_ns_) return;
    if (channel_.reconnect(cfg_.reconnect_timeout_ns)) {
      ++counters_.reconnects;
      only_check_ready_ = true;
      consecutive_failures_ = 0;
      enter(Meca500State::kWaitBanner, now);
    } else if (++reconnect_attempts_ >= cfg_.max_reconnects) {
      enter(Meca500State::kFailed, now);
      return;
    } else {
      next_reconnect_ns_ = now + cfg_.reconnect_interval_ns;
      return;
    }
  }
  // A bounded number of messages per call: a flood cannot take the tick.
  for (int k = 0; k < cfg_.max_messages_per_poll; ++k) {
    std::size_t n = 0;
    const hal::ChannelResult res = channel_.receive(rx_.data(), rx_.size(), n, now);
    if (res == hal::ChannelResult::kTimeout) break;
    if (res == hal::ChannelResult::kClosed || res == hal::ChannelResult::kError) {
      lostConnection(now);
      return;
    }
    ++counters_.messages;
    meca::Reply r;
    if (res == hal::ChannelResult::kOverflow || !meca::parseReply(rx_.data(), n, r)) {
      ++counters_.malformed;
      continue;
    }
    handle(r, now);
    if (state_ == Meca500State::kFailed) return;
  }
  const bool bring_up = state_ == Meca500State::kWaitBanner || state_ == Meca500State::kConfigure ||
                        state_ == Meca500State::kActivate || state_ == Meca500State::kHome;
  if (bring_up && now > deadline_ns_) {
    fail(now);
  } else if (state_ == Meca500State::kRun && now - last_status_request_ns_ >= cfg_.status_period_ns) {
    last_status_request_ns_ = now;
    sendCommand("GetStatusRobot");
  }
}

bool Meca500Driver::readJoints(hal::JointSample& sample) {
  poll();
  const hal::TimeNs now = clock_.now();
  for (std::size_t i = 0; i < 6; ++i) sample.q_rad[i] = joints_.q_deg[i] / kRadToDeg;
  sample.robot_time_us = joints_.t_us;
  sample.status = status_;
  sample.health.stamp_ns = joints_stamp_ns_;
  sample.health.sequence = sequence_;
  sample.health.error_count = counters_.malformed + counters_.send_errors;
  if (state_ == Meca500State::kFailed || state_ == Meca500State::kReconnect) {
    sample.health.status = hal::DeviceStatus::kTransportError;
  } else if (implausible_) {
    sample.health.status = hal::DeviceStatus::kInvalid;  // a record the arm cannot have produced
  } else if (state_ == Meca500State::kError || status_.error) {
    sample.health.status = hal::DeviceStatus::kDeviceError;
  } else if (!have_joints_) {
    sample.health.status = hal::DeviceStatus::kNotStarted;
  } else if (now - joints_stamp_ns_ > cfg_.stale_after_ns) {
    sample.health.status = hal::DeviceStatus::kStale;
  } else if (state_ != Meca500State::kRun) {
    sample.health.status = hal::DeviceStatus::kNotStarted;
  } else {
    sample.health.status = hal::DeviceStatus::kOk;
  }
  implausible_ = false;
  return have_joints_;
}

bool Meca500Driver::commandJointVelocity(const std::array<double, 6>& qdot) {
  if (state_ != Meca500State::kRun) return false;
  double w[6];
  for (std::size_t i = 0; i < 6; ++i) {
    if (!std::isfinite(qdot[i])) return false;
    w[i] = qdot[i] * kRadToDeg;
  }
  return sendCommand("MoveJointsVel", w, 6);
}

bool Meca500Driver::stop() {
  // Homing or activating: the queued motion is cleared (the robot stops it).
  if (state_ == Meca500State::kHome || state_ == Meca500State::kActivate) return sendCommand("ClearMotion");
  if (state_ != Meca500State::kRun) return state_ != Meca500State::kFailed;  // not moving under our command
  const double zero[6] = {0, 0, 0, 0, 0, 0};
  return sendCommand("MoveJointsVel", zero, 6);
}

bool Meca500Driver::resetError() {
  if (state_ != Meca500State::kError) return false;
  reset_requested_ = true;
  return sendCommand("ResetError") && sendCommand("ResumeMotion");
}

}  // namespace dentibot::drivers
