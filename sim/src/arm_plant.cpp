#include "dentibot/sim/arm_plant.h"

#include <algorithm>
#include <cmath>

namespace dentibot::sim {

using control::JointVector;

ArmPlant::ArmPlant(const ArmPlantConfig& config, const JointVector& q0) : config_(config), q_(q0) {
  config_.transport_delay_steps = std::clamp(config_.transport_delay_steps, 0, kMaxDelaySteps - 1);
  for (auto& v : delay_line_) v.setZero();
}

void ArmPlant::command(const JointVector& qdot, double t) {
  cmd_ = qdot;
  cmd_time_ = t;
}

void ArmPlant::step(double t, double dt) {
  // The robot's velocity timeout: no fresh command -> target 0.
  JointVector target = (t - cmd_time_) <= config_.velocity_timeout ? cmd_ : JointVector::Zero();
  for (int i = 0; i < control::kArmJoints; ++i) {
    const double vmax = config_.model.limits[static_cast<std::size_t>(i)].max_speed;
    target[i] = std::clamp(target[i], -vmax, vmax);
  }
  // Transport delay: a ring of the last targets.
  const int n = config_.transport_delay_steps;
  delay_line_[static_cast<std::size_t>(delay_head_)] = target;
  const int tail = (delay_head_ - n + kMaxDelaySteps) % kMaxDelaySteps;
  const JointVector delayed = delay_line_[static_cast<std::size_t>(tail)];
  delay_head_ = (delay_head_ + 1) % kMaxDelaySteps;

  // First-order lag, exact discretisation for a constant target over dt.
  const double a = std::exp(-dt / config_.lag_time_constant);
  const JointVector qdot_next = a * qdot_ + (1.0 - a) * delayed;
  JointVector q_next = q_ + 0.5 * dt * (qdot_ + qdot_next);
  JointVector v = qdot_next;
  for (int i = 0; i < control::kArmJoints; ++i) {
    const auto& lim = config_.model.limits[static_cast<std::size_t>(i)];
    if (q_next[i] > lim.max || q_next[i] < lim.min) {
      // Velocity moves stop short at joint limits.
      q_next[i] = std::clamp(q_next[i], lim.min, lim.max);
      v[i] = 0.0;
      ++limit_hits_;
    }
  }
  q_ = q_next;
  qdot_ = v;
}

JointVector ArmPlant::encoders() const {
  JointVector e;
  for (int i = 0; i < control::kArmJoints; ++i) {
    e[i] = std::round(q_[i] / config_.encoder_resolution) * config_.encoder_resolution;
  }
  return e;
}

}  // namespace dentibot::sim
