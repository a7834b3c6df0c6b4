#include "dentibot/control/patient_pose_estimator.h"

#include <Eigen/Cholesky>
#include <cmath>

namespace dentibot::control {

PtmJacobian ptmTwistJacobian(const PtmGeometry& geometry, const Transform& T_B_A) {
  PtmJacobian J;
  for (int i = 0; i < kPtmStrings; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Vec3 Ra = T_B_A.R * geometry.a_A[k];
    const Vec3 d = Ra + T_B_A.t - geometry.b_B[k];
    const Vec3 u = d / d.norm();
    J.block<1, 3>(i, 0) = u.transpose();
    J.block<1, 3>(i, 3) = Ra.cross(u).transpose();
  }
  return J;
}

bool ptmPoseCovariance(const PtmGeometry& geometry, const Transform& T_B_A, double sigma_l, Mat6* covariance) {
  const PtmJacobian J = ptmTwistJacobian(geometry, T_B_A);
  if (!J.allFinite()) return false;
  const Eigen::LLT<Mat6> llt(J.transpose() * J);
  if (llt.info() != Eigen::Success) return false;
  const Mat6 C = (sigma_l * sigma_l) * llt.solve(Mat6::Identity());
  if (!C.allFinite()) return false;
  *covariance = 0.5 * (C + C.transpose());
  return true;
}

Mat6 toothPoseCovariance(const Mat6& covariance_B, const Transform& T_G_B, const Transform& T_B_A,
                         const Transform& T_A_P) {
  Mat6 M = Mat6::Zero();
  M.topLeftCorner<3, 3>() = T_G_B.R;
  M.topRightCorner<3, 3>() = -T_G_B.R * skew(T_B_A.R * T_A_P.t);
  M.bottomRightCorner<3, 3>() = T_G_B.R;
  const Mat6 C = M * covariance_B * M.transpose();
  return 0.5 * (C + C.transpose());
}

double speedLowerBound(const Vec3& x, const Mat3& covariance, double sigmas) {
  if (!x.allFinite() || !covariance.allFinite()) return std::nan("");
  const double n = x.norm();
  if (n == 0.0) return 0.0;
  const Vec3 u = x / n;
  const double var = u.dot(covariance * u);
  return std::fmax(0.0, n - sigmas * std::sqrt(std::fmax(var, 0.0)));
}

double PatientPoseEstimator::linearSpeedLowerBound(double sigmas) const {
  return speedLowerBound(v_, P_.block<3, 3>(6, 6), sigmas);
}

double PatientPoseEstimator::angularSpeedLowerBound(double sigmas) const {
  return speedLowerBound(w_, P_.block<3, 3>(9, 9), sigmas);
}

PatientPoseEstimator::PatientPoseEstimator(const PtmGeometry& geometry, const Transform& T_A_P,
                                           const PatientPoseEstimatorConfig& config)
    : geometry_(geometry), T_A_P_(T_A_P), cfg_(config) {}

void PatientPoseEstimator::predict(double dt) {
  T_G_P_.t += v_ * dt;
  T_G_P_.R = rotationFromVector(w_ * dt) * T_G_P_.R;
  // F = I + dt [0 0 I 0; 0 0 0 I; 0 0 0 0; 0 0 0 0]; P = F P F^T + Q.
  Mat12 F = Mat12::Identity();
  F.block<3, 3>(0, 6) = dt * Mat3::Identity();
  F.block<3, 3>(3, 9) = dt * Mat3::Identity();
  P_ = F * P_ * F.transpose();
  const double dt2 = dt * dt, dt3 = dt2 * dt;
  const double q[2] = {cfg_.accel_density, cfg_.angular_accel_density};
  for (int block = 0; block < 2; ++block) {
    const int p = 3 * block, v = 6 + 3 * block;  // pose and velocity rows of this block
    for (int a = 0; a < 3; ++a) {
      P_(p + a, p + a) += q[block] * dt3 / 3.0;
      P_(p + a, v + a) += q[block] * dt2 / 2.0;
      P_(v + a, p + a) += q[block] * dt2 / 2.0;
      P_(v + a, v + a) += q[block] * dt;
    }
  }
}

bool PatientPoseEstimator::update(const Transform& T_G_B, const Transform& T_B_A, double dt) {
  Mat6 C_B;
  if (!ptmPoseCovariance(geometry_, T_B_A, cfg_.string_sigma, &C_B)) {
    if (initialised_ && dt > 0.0) predict(dt);
    return false;
  }
  const Mat6 R_z = toothPoseCovariance(C_B, T_G_B, T_B_A, T_A_P_);
  const Transform z = T_G_B * T_B_A * T_A_P_;
  R_z_ = R_z;
  if (!initialised_ || !(dt > 0.0)) {
    T_G_P_ = z;
    v_.setZero();
    w_.setZero();
    P_.setZero();
    P_.topLeftCorner<6, 6>() = R_z;
    P_.block<3, 3>(6, 6) = Mat3::Identity() * (cfg_.initial_speed_sigma * cfg_.initial_speed_sigma);
    P_.block<3, 3>(9, 9) = Mat3::Identity() * (cfg_.initial_angular_speed_sigma * cfg_.initial_angular_speed_sigma);
    nis_ = 0.0;
    initialised_ = true;
    return true;
  }
  predict(dt);
  Vec6 y;
  y.head<3>() = z.t - T_G_P_.t;
  y.tail<3>() = rotationVector(z.R * T_G_P_.R.transpose());
  // H = [I6 0]: H P H^T is P's top-left block, P H^T its left six columns.
  const Mat6 S = P_.topLeftCorner<6, 6>() + R_z;
  const Eigen::LLT<Mat6> llt(S);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::Matrix<double, 12, 6> PHt = P_.leftCols<6>();
  const Eigen::Matrix<double, 12, 6> K = llt.solve(PHt.transpose()).transpose();
  const Vec12 delta = K * y;
  nis_ = y.dot(llt.solve(y));
  T_G_P_.t += delta.segment<3>(0);
  T_G_P_.R = rotationFromVector(delta.segment<3>(3)) * T_G_P_.R;
  v_ += delta.segment<3>(6);
  w_ += delta.segment<3>(9);
  // Joseph form: P = (I - K H) P (I - K H)^T + K R_z K^T.
  Mat12 IKH = Mat12::Identity();
  IKH.leftCols<6>() -= K;
  P_ = IKH * P_ * IKH.transpose() + K * R_z * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose());
  return true;
}

}  // namespace dentibot::control
