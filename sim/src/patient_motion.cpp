#include "dentibot/sim/patient_motion.h"

#include <cmath>

#include "dentibot/sim/xorshift.h"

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

control::Transform LinearRampMotion::displacement(double t) const {
  const double s = std::fmin(std::fmax(t - config_.start, 0.0), config_.duration);
  return control::Transform::fromParts(control::Mat3::Identity(), config_.direction_A * (config_.speed * s));
}

RandomMotion::RandomMotion(const RandomMotionConfig& config) : config_(config) {
  Xorshift64Star rng(config.seed * 0x9E3779B97F4A7C15ULL + 0x5851F42D4C957F2DULL);
  for (std::size_t a = 0; a < axes_.size(); ++a) {
    const double rate_bound = (a < 3 ? config.max_speed : config.max_angular_speed) / std::sqrt(3.0);
    Axis& ax = axes_[a];
    double rate_sum = 0.0;
    for (int k = 0; k < kHarmonics; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const double u = 0.5 * (rng.uniformSigned() + 1.0);
      ax.omega[i] = 2 * kPi * (config.min_frequency + u * (config.max_frequency - config.min_frequency));
      ax.phase[i] = kPi * rng.uniformSigned();
      const double weight = 0.25 + 0.75 * 0.5 * (rng.uniformSigned() + 1.0);
      ax.amplitude[i] = weight / ax.omega[i];  // rate contribution = weight
      rate_sum += weight;
    }
    for (double& amp : ax.amplitude) amp *= rate_bound / rate_sum;
  }
}

double RandomMotion::Axis::value(double t) const {
  double v = 0.0;
  for (std::size_t i = 0; i < amplitude.size(); ++i) v += amplitude[i] * (std::sin(omega[i] * t + phase[i]) - std::sin(phase[i]));
  return v;
}

control::Transform RandomMotion::displacement(double t) const {
  const control::Vec3 p(axes_[0].value(t), axes_[1].value(t), axes_[2].value(t));
  return control::Transform::fromParts(control::rotationFromEuler(axes_[3].value(t), axes_[4].value(t), axes_[5].value(t)), p);
}

}  // namespace dentibot::sim
