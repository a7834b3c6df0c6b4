#include "dentibot/sim/patient_motion.h"

#include <cmath>

namespace dentibot::sim {

using control::kPi;

SlantedCircleMotion::SlantedCircleMotion(const SlantedCircleConfig& config) : config_(config) {
  // Path length of one loop of (r cos u, r sin u, (depth/2) sin u): Simpson's rule.
  const double r = config_.radius, h = 0.5 * config_.depth;
  const int n = 2000;
  double len = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double u = 2 * kPi * i / n;
    const double speed = std::sqrt(r * r + h * h * std::cos(u) * std::cos(u));
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
    len += w * speed;
  }
  len *= (2 * kPi / n) / 3.0;
  period_ = len / config_.mean_speed;
}

control::Transform SlantedCircleMotion::displacement(double t) const {
  const double u = 2 * kPi * t / period_;
  const double r = config_.radius, h = 0.5 * config_.depth, a = config_.angle_amplitude;
  // Starts at rest pose: the circle passes through the origin at u = 0.
  const control::Vec3 p(r * (std::cos(u) - 1.0), r * std::sin(u), h * std::sin(u));
  const double roll = a * std::sin(u), pitch = a * std::sin(u + 2 * kPi / 3), yaw = a * std::sin(u + 4 * kPi / 3);
  const double pitch0 = a * std::sin(2 * kPi / 3), yaw0 = a * std::sin(4 * kPi / 3);
  // Angles relative to their values at t = 0 so that D(0) = identity.
  return control::Transform::fromParts(control::rotationFromEuler(roll, pitch - pitch0, yaw - yaw0), p);
}

}  // namespace dentibot::sim
