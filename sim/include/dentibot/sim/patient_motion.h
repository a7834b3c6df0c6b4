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

}  // namespace dentibot::sim
