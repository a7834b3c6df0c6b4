// Simulated Meca500 joint dynamics for closed-loop runs: the commanded joint
// velocity reaches the joints after a transport delay of whole plant steps
// and through a first-order lag; joint speeds and positions are limited as on
// the robot; without a fresh command within the velocity timeout the arm
// decelerates to rest (the robot's own dead-man); encoders are quantised.
//
// Units: rad, rad/s, s. The plant's geometry (its "true" DH table) is its
// own and may differ from the controller's nominal model.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/control/meca500_kinematics.h"

namespace dentibot::sim {

struct ArmPlantConfig {
  control::ArmModel model = control::meca500R3Nominal();
  double lag_time_constant = 0.015;   // s
  int transport_delay_steps = 10;     // plant steps (10 x 1 ms = one 100 Hz tick)
  double velocity_timeout = 0.05;     // s, as SetVelTimeout's default
  double encoder_resolution = 1e-6;   // rad per count
};

class ArmPlant {
 public:
  static constexpr int kMaxDelaySteps = 64;

  ArmPlant(const ArmPlantConfig& config, const control::JointVector& q0);

  // The controller's command at time t (s).
  void command(const control::JointVector& qdot, double t);
  // Advance the plant by dt to time t + dt.
  void step(double t, double dt);
  // The robot's SetVelTimeout.
  void setVelocityTimeout(double seconds) { config_.velocity_timeout = seconds; }

  const control::JointVector& q() const { return q_; }            // true joint positions
  const control::JointVector& qdot() const { return qdot_; }      // true joint velocities
  control::JointVector encoders() const;                          // quantised, as read
  const ArmPlantConfig& config() const { return config_; }
  std::uint32_t limitHits() const { return limit_hits_; }

 private:
  ArmPlantConfig config_;
  control::JointVector q_;
  control::JointVector qdot_ = control::JointVector::Zero();
  control::JointVector cmd_ = control::JointVector::Zero();
  double cmd_time_ = -1e9;
  std::array<control::JointVector, kMaxDelaySteps> delay_line_{};
  int delay_head_ = 0;
  std::uint32_t limit_hits_ = 0;
};

}  // namespace dentibot::sim
