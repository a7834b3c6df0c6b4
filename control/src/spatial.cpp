#include "dentibot/control/spatial.h"

#include <cmath>

namespace dentibot::control {

Mat3 rotX(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << 1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c;
  return R;
}

Mat3 rotY(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c;
  return R;
}

Mat3 rotZ(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  return R;
}

Mat3 rotationFromEuler(double phi, double psi, double theta) { return rotX(phi) * rotY(psi) * rotZ(theta); }

Vec3 eulerFromRotation(const Mat3& R) {
  // R(0,2) = sin(psi); R(1,2) = -sin(phi)cos(psi); R(2,2) = cos(phi)cos(psi);
  // R(0,1) = -cos(psi)sin(theta); R(0,0) = cos(psi)cos(theta).
  const double s = std::fmax(-1.0, std::fmin(1.0, R(0, 2)));
  const double psi = std::asin(s);
  if (std::fabs(s) > 1.0 - 1e-12) {
    // Gimbal lock: only phi +- theta is defined; put it all in phi.
    const double phi = std::atan2(R(2, 1), R(1, 1));
    return Vec3(phi, psi, 0.0);
  }
  const double phi = std::atan2(-R(1, 2), R(2, 2));
  const double theta = std::atan2(-R(0, 1), R(0, 0));
  return Vec3(phi, psi, theta);
}

Transform transformFromPose(const PoseVector& pose) {
  return Transform::fromParts(rotationFromEuler(pose.phi(), pose.psi(), pose.theta()), pose.position());
}

PoseVector poseFromTransform(const Transform& T) {
  PoseVector pose;
  pose.p << T.t, eulerFromRotation(T.R);
  return pose;
}

Vec3 rotationVector(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.axis() * aa.angle();
}

double quaternionDistance(const Mat3& R_a, const Mat3& R_b) {
  const Eigen::Quaterniond q_a(R_a), q_b(R_b);
  return std::acos(std::fmin(1.0, std::fabs(q_a.normalized().dot(q_b.normalized()))));
}

Mat3 rotationFromVector(const Vec3& rv) {
  const double angle = rv.norm();
  if (angle < 1e-300) return Mat3::Identity();
  return Eigen::AngleAxisd(angle, rv / angle).toRotationMatrix();
}

}  // namespace dentibot::control
