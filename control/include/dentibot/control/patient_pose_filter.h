// The tooth's pose in the world, filtered: an alpha-beta (constant-velocity)
// tracker on T_G_P = T_G_R(q) * T_R_F * T_F_P(PTM).
//
// Why in the world frame: the PTM's string quantisation and noise (about
// 0.5 mm and 2 deg per sample, docs/experiments/README.md) are what the raw
// relative pose carries into the position loop, which then jerks the file
// along its axis by tenths of a millimetre at every sample. The arm's own
// motion is known exactly from its encoders; only the patient's motion is
// uncertain, and it is smooth (S3: at most 2.5 mm/s and 1 deg/s). So the
// filter runs on the patient's pose in the world and the controller
// recomposes the relative pose with the current arm pose,
//   T_F_P = (T_G_R(q) T_R_F)^-1 * T_G_P_filtered,
// which leaves the arm's own motion unfiltered in the feedback (no added
// lag in the position loop) while the patient's pose loses most of its noise.
//
// Per axis of position and for the rotation (on its tangent space):
//   predict  x- = x + v dt                 R- = Exp(w dt) R
//   residual r  = x_meas - x-              r  = Log(R_meas R-^T)
//   correct  x  = x- + alpha r             R  = Exp(alpha r) R-
//            v  = v + (beta / dt) r        w  = w + (beta / dt) r
// with the critically damped gains alpha = 1 - theta^2, beta = (1 - theta)^2
// (theta in [0, 1): 0 passes the measurement through, larger is smoother).
// A constant velocity is tracked without steady-state error; the
// steady-state noise variance ratio is (2 alpha^2 + 2 beta - 3 alpha beta) /
// (alpha (4 - 2 alpha - beta)) (the classical alpha-beta result).
//
// Fixed size, no heap. Units: m, rad, s.
#pragma once

#include "dentibot/control/spatial.h"

namespace dentibot::control {

struct PatientPoseFilterConfig {
  double theta = 0.9;  // 0: no filtering
  double alpha() const { return 1.0 - theta * theta; }
  double beta() const { return (1.0 - theta) * (1.0 - theta); }
};

// The steady-state ratio of the filtered position's noise variance to the
// measurement's (white measurement noise, constant-velocity truth).
double alphaBetaNoiseVarianceRatio(double alpha, double beta);

class PatientPoseFilter {
 public:
  explicit PatientPoseFilter(const PatientPoseFilterConfig& config = {}) : cfg_(config) {}

  void reset() { initialised_ = false; }
  // One measurement dt after the previous one (dt > 0; the first one
  // initialises the filter at rest). Returns the filtered pose.
  const Transform& update(const Transform& T_G_P_meas, double dt);

  bool initialised() const { return initialised_; }
  const Transform& pose() const { return T_G_P_; }
  const Vec3& linearVelocity() const { return v_; }   // m/s, world frame
  const Vec3& angularVelocity() const { return w_; }  // rad/s, world frame

 private:
  PatientPoseFilterConfig cfg_;
  Transform T_G_P_{};
  Vec3 v_ = Vec3::Zero(), w_ = Vec3::Zero();
  bool initialised_ = false;
};

}  // namespace dentibot::control
