// Meca500 over its control port (TCP 10000) as a hal::ArmPort: an explicit
// state machine on a hal::MessageChannel (a TCP socket on the robot, the
// simulated link in the plant simulator):
//
//   WaitBanner   [3000] on connect ([3001]: another client holds the port -> Failed)
//   Configure    SetCtrlPortMonitoring(1), SetMonitoringInterval(T),
//                SetRealTimeMonitoring(2210), SetVelTimeout(t) -> [2117];
//                GetStatusRobot -> [2007]: in error -> ResetError first;
//                activated and homed -> Run
//   Activate     ActivateRobot -> [2000]
//   Home         Home -> [2002]
//   Run          [2210][t,q] records give the joints; MoveJointsVel streams
//                the velocity (deg/s); GetStatusRobot every status period
//   Error        the robot reported an error (1xxx reply to a command, 3005):
//                motion is refused until resetError() (operator action)
//   Failed       bring-up failed max_failures times in a row, or the channel closed
//
// A bring-up step that sees no reply before its deadline counts a failure
// and restarts from Configure. All work happens in poll(), which
// readJoints() calls; nothing blocks (receive deadlines are "now").
// No heap, no exceptions.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/drivers/meca500_protocol.h"
#include "dentibot/hal/arm_port.h"
#include "dentibot/hal/clock.h"
#include "dentibot/hal/message_channel.h"

namespace dentibot::drivers {

enum class Meca500State : std::uint8_t { kWaitBanner = 0, kConfigure, kActivate, kHome, kRun, kError, kFailed };
const char* toString(Meca500State s);

struct Meca500DriverConfig {
  double monitoring_interval_s = 0.01;     // one record per controller tick
  double velocity_timeout_s = 0.05;        // the robot's dead-man (SetVelTimeout)
  hal::TimeNs banner_timeout_ns = 2'000'000'000;
  hal::TimeNs reply_timeout_ns = 1'000'000'000;   // configuration and activation replies
  hal::TimeNs homing_timeout_ns = 10'000'000'000; // Home takes seconds on the robot
  hal::TimeNs stale_after_ns = 30'000'000;        // joints older than this: stale
  hal::TimeNs status_period_ns = 100'000'000;     // GetStatusRobot while running
  int max_failures = 3;
};

struct Meca500Counters {
  std::uint32_t messages = 0;      // received
  std::uint32_t malformed = 0;     // not a reply, or a reply with an unreadable payload
  std::uint32_t joint_records = 0;
  std::uint32_t error_replies = 0;
  std::uint32_t failures = 0;      // bring-up steps that timed out or were refused
  std::uint32_t send_errors = 0;
};

class Meca500Driver final : public hal::ArmPort {
 public:
  Meca500Driver(hal::MessageChannel& channel, const hal::Clock& clock, const Meca500DriverConfig& config = {});

  // Drain the channel and advance the state machine.
  void poll();

  bool readJoints(hal::JointSample& sample) override;
  // Only in Run; rad/s in, deg/s on the wire. False when refused.
  bool commandJointVelocity(const std::array<double, 6>& qdot_rad_s) override;
  bool stop() override;
  // Operator action after an error: ResetError and ResumeMotion, back to Run.
  bool resetError();

  Meca500State state() const { return state_; }
  const Meca500Counters& counters() const { return counters_; }
  const hal::ArmStatus& status() const { return status_; }

 private:
  void handle(const meca::Reply& r, hal::TimeNs now);
  void enter(Meca500State s, hal::TimeNs now);
  void fail(hal::TimeNs now);
  bool send(const char* text, std::size_t n);
  bool sendCommand(const char* name);
  bool sendCommand(const char* name, const double* args, int count);
  void startConfigure(hal::TimeNs now);

  hal::MessageChannel& channel_;
  const hal::Clock& clock_;
  Meca500DriverConfig cfg_;
  Meca500State state_ = Meca500State::kWaitBanner;
  hal::TimeNs deadline_ns_ = 0;
  hal::TimeNs last_status_request_ns_ = 0;
  int consecutive_failures_ = 0;
  bool waiting_status_ = false;  // Configure: the [2007] after [2117]
  bool waiting_reset_ = false;

  hal::ArmStatus status_;
  meca::RtJoints joints_;
  bool have_joints_ = false;
  hal::TimeNs joints_stamp_ns_ = 0;
  std::uint32_t sequence_ = 0;
  Meca500Counters counters_;
  std::array<char, 512> rx_{};
  std::array<char, 160> tx_{};
};

}  // namespace dentibot::drivers
