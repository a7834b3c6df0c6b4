#include "dentibot/control/patient_pose_filter.h"

namespace dentibot::control {

double alphaBetaNoiseVarianceRatio(double alpha, double beta) {
  return (2.0 * alpha * alpha + 2.0 * beta - 3.0 * alpha * beta) / (alpha * (4.0 - 2.0 * alpha - beta));
}

const Transform& PatientPoseFilter::update(const Transform& T_G_P_meas, double dt) {
  if (!initialised_ || !(dt > 0.0) || cfg_.theta <= 0.0) {
    T_G_P_ = T_G_P_meas;
    v_.setZero();
    w_.setZero();
    initialised_ = true;
    return T_G_P_;
  }
  const double a = cfg_.alpha(), b = cfg_.beta();
  // Position.
  const Vec3 x_pred = T_G_P_.t + v_ * dt;
  const Vec3 r_x = T_G_P_meas.t - x_pred;
  T_G_P_.t = x_pred + a * r_x;
  v_ += (b / dt) * r_x;
  // Orientation, on the tangent space at the prediction (world-frame rates).
  const Mat3 R_pred = rotationFromVector(w_ * dt) * T_G_P_.R;
  const Vec3 r_R = rotationVector(T_G_P_meas.R * R_pred.transpose());
  T_G_P_.R = rotationFromVector(a * r_R) * R_pred;
  w_ += (b / dt) * r_R;
  return T_G_P_;
}

}  // namespace dentibot::control
