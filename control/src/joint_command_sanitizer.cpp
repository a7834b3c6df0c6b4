#include "dentibot/control/joint_command_sanitizer.h"

#include <algorithm>

namespace dentibot::control {

SanitizedCommand sanitizeJointVelocity(const JointVector& requested, const JointVector& previous,
                                       const ArmModel& arm, const SanitizerConfig& config, double dt) {
  SanitizedCommand out;
  JointVector v = requested;
  if (!v.allFinite()) {
    out.non_finite = true;
    v.setZero();
  }
  const double dv = config.max_joint_accel * dt;
  const bool prev_ok = previous.allFinite();
  for (int i = 0; i < kArmJoints; ++i) {
    const double vmax = arm.limits[static_cast<std::size_t>(i)].max_speed;
    const double c = std::clamp(v[i], -vmax, vmax);
    if (c != v[i]) out.clamped = true;
    v[i] = c;
    const double p = prev_ok ? previous[i] : 0.0;
    const double r = std::clamp(v[i], p - dv, p + dv);
    if (r != v[i]) out.rate_limited = true;
    v[i] = r;
  }
  out.qdot = v;
  return out;
}

}  // namespace dentibot::control
