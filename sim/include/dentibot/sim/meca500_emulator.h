// The Meca500's control port as the robot serves it, on the plant's arm:
// speaks the text protocol of INTERFACES.md 1.2 on a hal::MessageChannel
// (the simulated link, or a TCP socket in the driver tests) so the real
// driver (drivers/meca500_driver.h) runs against it. Activation and homing
// take time; motion needs both; MoveJointsVel streams into the arm plant,
// whose velocity timeout SetVelTimeout sets; real-time monitoring sends
// [2210] joint records and [2230] cycle ends every monitoring interval on
// the control connection once SetCtrlPortMonitoring(1) is given.
//
// Fault injection at this seam: injectError() (a motion error: [3005], the
// arm stops until ResetError), setMonitoringPaused() (records stop coming),
// and the link's disconnect(). No heap, no exceptions.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/hal/message_channel.h"
#include "dentibot/sim/arm_plant.h"

namespace dentibot::sim {

struct Meca500EmulatorConfig {
  double activation_time = 0.2;  // s until [2000]
  double homing_time = 0.5;      // s until [2002]
  bool start_activated_and_homed = false;  // the bench's usual state at the start of a procedure
  std::int64_t robot_clock_offset_us = 1'000'000;  // the robot's own monotonic clock
};

class Meca500Emulator {
 public:
  Meca500Emulator(hal::MessageChannel& channel, ArmPlant& arm, const Meca500EmulatorConfig& config = {});

  // At every plant step, after the arm has stepped to time t (s).
  void step(double t);

  void injectError(double t);
  void setMonitoringPaused(bool paused) { monitoring_paused_ = paused; }
  // A stalled robot: it goes on reading (and obeying) the commands but
  // sends nothing at all, neither replies nor joint records.
  void setMuted(bool muted) { muted_ = muted; }
  // The monitoring port's clients (wire/robot_control_port.h): the
  // real-time monitoring stream goes there too (nullptr: the control
  // connection only, when SetCtrlPortMonitoring asked for it).
  void setMonitoringPort(hal::MessageChannel* port) { monitoring_port_ = port; }
  // Joint records whose first value reads "nan" (a corrupted measurement).
  void setCorruptJointRecords(bool corrupt) { corrupt_records_ = corrupt; }

  bool activated() const { return activated_; }
  bool homed() const { return homed_; }
  bool inError() const { return error_; }
  std::uint32_t velocityCommands() const { return velocity_commands_; }
  // The name of the last command received (case-insensitive comparison).
  bool lastCommandIs(const char* name) const;
  std::uint32_t rejectedCommands() const { return rejected_; }

 private:
  void handle(const char* msg, std::size_t n, double t);
  void reply(std::uint16_t code, const char* payload);
  void replyTo(hal::MessageChannel& to, std::uint16_t code, const char* payload);
  void sendJoints(std::uint16_t code, double t, bool with_stamp, hal::MessageChannel& to);

  hal::MessageChannel& channel_;
  ArmPlant& arm_;
  Meca500EmulatorConfig cfg_;
  bool greeted_ = false;
  bool activated_ = false, homed_ = false, error_ = false, paused_ = false;
  double activation_done_ = -1.0, homing_done_ = -1.0;  // s, pending completions
  bool ctrl_port_monitoring_ = false;
  bool monitor_joints_ = false;
  bool monitoring_paused_ = false;
  bool corrupt_records_ = false;
  bool muted_ = false;
  hal::MessageChannel* monitoring_port_ = nullptr;
  double monitoring_interval_ = 0.015;  // s
  double next_record_ = 0.0;
  std::uint32_t velocity_commands_ = 0, rejected_ = 0;
  char last_command_[32] = {};
  std::array<char, 256> rx_{};
  std::array<char, 256> tx_{};
};

}  // namespace dentibot::sim
