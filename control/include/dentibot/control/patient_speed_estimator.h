// The patient's speed from the measured tooth pose in the world: the pose
// T_G_P = T_G_R(q) * T_R_F * T_F_P(PTM) is kept over a sliding window and
// the speed is the displacement across the window divided by its length
// (translation of the tooth origin; rotation angle of R(t) R(t - W)^T).
// Averaging over the window is what keeps the PTM's sample-to-sample noise
// (docs/experiments/README.md) from reading as motion; the window trades
// that noise against the detection delay of a sudden movement.
//
// Fixed capacity, no heap. Units: m, rad, s.
#pragma once

#include <array>
#include <cstdint>

#include "dentibot/control/spatial.h"

namespace dentibot::control {

class PatientSpeedEstimator {
 public:
  static constexpr int kCapacity = 2048;
  // window_samples: W / sample period (e.g. 100 for 1 s at 100 Hz), <= kCapacity - 1.
  explicit PatientSpeedEstimator(int window_samples = 100);

  void reset();
  void push(const Transform& T_G_P);
  bool valid() const { return count_ > window_; }
  // Mean speeds over the window; 0 until valid.
  double linearSpeed(double sample_period) const;
  double angularSpeed(double sample_period) const;
  int window() const { return window_; }

 private:
  const Transform& at(int age) const;  // age 0: newest
  std::array<Transform, kCapacity> ring_{};
  int window_;
  int head_ = 0;
  int count_ = 0;
};

}  // namespace dentibot::control
