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
//   Error        the robot reported an error (1xxx reply to a command, 3005),
//                or its status in Run says deactivated, not homed or paused:
//                motion is refused until resetError() (operator action), after
//                which the robot's state is checked again (Configure)
//   Reconnect    the connection dropped: the channel is re-opened every
//                reconnect_interval (each attempt waits at most
//                reconnect_timeout); then the bring-up again, except that a
//                robot found deactivated or not homed is not activated or
//                homed by the driver (the arm would move): Error, for the
//                operator. max_reconnects attempts, then Failed
//   Failed       bring-up failed max_failures times in a row, or refused as a
//                second client, or no reconnection
//
// The robot's own velocity timeout stops the arm whenever the stream of
// velocity commands stops (a dropped connection, a stalled controller).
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

enum class Meca500State : std::uint8_t { kWaitBanner = 0, kConfigure, kActivate, kHome, kRun, kError, kFailed, kReconnect };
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
  hal::TimeNs reconnect_interval_ns = 1'000'000'000;
  hal::TimeNs reconnect_timeout_ns = 2'000'000;  // bounded wait inside the loop
  int max_reconnects = 30;
  int max_messages_per_poll = 64;  // a flood of records is drained over several ticks
  // Plausibility of every joint record (INTERFACES.md 1.1, R3): within the
  // joint ranges (+- range_tolerance_deg), no faster than the joint's
  // maximum speed times speed_margin since the previous record by the
  // robot's own clock, the robot's timestamp increasing (a repeated stamp is
  // no new sample: a frozen stream goes stale; a stamp going back is
  // implausible).
  bool check_plausibility = true;
  std::array<double, 6> q_min_deg{-175, -70, -135, -170, -115, -36000};
  std::array<double, 6> q_max_deg{175, 90, 70, 170, 115, 36000};
  std::array<double, 6> max_speed_deg_s{150, 150, 180, 300, 300, 500};
  double range_tolerance_deg = 1.0;
  double speed_margin = 1.5;
};

struct Meca500Counters {
  std::uint32_t messages = 0;      // received
  std::uint32_t malformed = 0;     // not a reply, or a reply with an unreadable payload
  std::uint32_t joint_records = 0;
  std::uint32_t error_replies = 0;
  std::uint32_t failures = 0;      // bring-up steps that timed out or were refused
  std::uint32_t send_errors = 0;
  std::uint32_t implausible_records = 0;  // out of range, too fast, or stamped backwards
  std::uint32_t repeated_records = 0;     // the robot's timestamp did not advance
  std::uint32_t disconnects = 0;
  std::uint32_t reconnects = 0;    // successful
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
  void lostConnection(hal::TimeNs now);
  bool plausible(const meca::RtJoints& j) const;

  hal::MessageChannel& channel_;
  const hal::Clock& clock_;
  Meca500DriverConfig cfg_;
  Meca500State state_ = Meca500State::kWaitBanner;
  hal::TimeNs deadline_ns_ = 0;
  hal::TimeNs last_status_request_ns_ = 0;
  int consecutive_failures_ = 0;
  bool waiting_status_ = false;  // Configure: the [2007] after [2117]
  bool waiting_reset_ = false;
  bool only_check_ready_ = false;
  bool reset_requested_ = false;
  bool implausible_ = false;       // a record was refused since the last readJoints()   // the operator's resetError(): only it leaves Error   // bring-up after a dropped connection: no activation, no homing
  int reconnect_attempts_ = 0;
  hal::TimeNs next_reconnect_ns_ = 0;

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
