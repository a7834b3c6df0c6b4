// Motion of the patient's jaw (the Stewart platform of the evaluation,
// SPEC 11.3): a slanted circle of radius 20 mm whose depth varies by 20 mm
// over one loop, with roll, pitch and yaw following sinusoids of 5 deg
// amplitude; the loop period is set so the mean linear speed is the one
// asked for. The pose returned is the displacement D(t) of the jaw from its
// rest pose, expressed in the platform's frame: T_W_A(t) = T_W_A0 * D(t)
// when the platform frame coincides with {A} at rest.
//
// Units: m, rad, s.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/control/spatial.h"

namespace dentibot::sim {

struct SlantedCircleConfig {
  double radius = 0.020;        // m
  double depth = 0.020;         // m, peak to peak along z over one loop
  double angle_amplitude = control::degToRad(5.0);
  double mean_speed = 0.0025;   // m/s along the path
};

class SlantedCircleMotion {
 public:
  explicit SlantedCircleMotion(const SlantedCircleConfig& config);

  // Displacement at time t; D(0) = identity.
  control::Transform displacement(double t) const;
  double period() const { return period_; }
  const SlantedCircleConfig& config() const { return config_; }

 private:
  SlantedCircleConfig config_;
  double period_;
};

// The linear platform of the 1-D parameter experiments (SPEC 11.1): at
// rest until `start`, then a straight ramp at constant speed along
// direction_A (a unit vector in the platform frame at rest) for `duration`
// seconds, then at rest again.
struct LinearRampConfig {
  control::Vec3 direction_A = control::Vec3::UnitX();
  double speed = 13.3e-3;  // m/s
  double start = 1.0;      // s
  double duration = 10.0;  // s
};

class LinearRampMotion {
 public:
  explicit LinearRampMotion(const LinearRampConfig& config) : config_(config) {}
  control::Transform displacement(double t) const;
  const LinearRampConfig& config() const { return config_; }

 private:
  LinearRampConfig config_;
};

// Random jaw motion bounded by the tolerable speeds of S3: per axis (x, y, z
// and the three Euler angles) a sum of sinusoids with seeded frequencies in
// [min_frequency, max_frequency], phases and weights, scaled so that the sum
// of |amplitude * omega| over the sinusoids -- a hard bound on that axis'
// rate -- is max_speed / sqrt(3) (max_angular_speed / sqrt(3) for the
// angles). The speed of the translation can therefore never exceed
// max_speed, and the Euler rates' norm never exceeds max_angular_speed.
// Stateless in t, so it can be evaluated at any time.
struct RandomMotionConfig {
  double max_speed = 2.5e-3;                                   // m/s
  double max_angular_speed = control::degToRad(1.0);           // rad/s
  double min_frequency = 0.01;                                 // Hz
  double max_frequency = 0.1;                                  // Hz
  std::uint64_t seed = 1;
};

class RandomMotion {
 public:
  static constexpr int kHarmonics = 4;
  explicit RandomMotion(const RandomMotionConfig& config);
  control::Transform displacement(double t) const;
  const RandomMotionConfig& config() const { return config_; }

 private:
  struct Axis {
    std::array<double, kHarmonics> amplitude{}, omega{}, phase{};
    double value(double t) const;
  };
  RandomMotionConfig config_;
  std::array<Axis, 6> axes_{};
};

}  // namespace dentibot::sim
