#include "dentibot/control/meca500_kinematics.h"

#include <cmath>

namespace dentibot::control {
namespace {

// T <- T * Rz(th) Tz(d) Tx(a) Rx(alpha), written out. With the columns
// c0, c1, c2 of R and the link's ct, st, ca, sa:
//   c0' = ct c0 + st c1,  m = -st c0 + ct c1,
//   c1' = ca m + sa c2,   c2' = -sa m + ca c2,   t' = t + a c0' + d c2.
inline void appendLink(Transform& T, double th, double a, double d, double ca, double sa) {
  const double ct = std::cos(th), st = std::sin(th);
  const Vec3 c0 = T.R.col(0), c1 = T.R.col(1), c2 = T.R.col(2);
  const Vec3 n0 = ct * c0 + st * c1;
  const Vec3 m = ct * c1 - st * c0;
  T.R.col(0) = n0;
  T.R.col(1) = ca * m + sa * c2;
  T.R.col(2) = ca * c2 - sa * m;
  T.t += a * n0 + d * c2;
}

}  // namespace

ArmKinematics::ArmKinematics(const ArmModel& arm) : arm_(arm) {
  for (std::size_t i = 0; i < kArmJoints; ++i) {
    cos_alpha_[i] = std::cos(arm.dh[i].alpha);
    sin_alpha_[i] = std::sin(arm.dh[i].alpha);
  }
}

Transform ArmKinematics::forward(const JointVector& q) const {
  Transform T;
  for (int i = 0; i < kArmJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const DhRow& r = arm_.dh[k];
    appendLink(T, q[i] + r.theta_offset, r.a, r.d, cos_alpha_[k], sin_alpha_[k]);
  }
  return T;
}

std::array<Transform, kArmJoints + 1> ArmKinematics::frames(const JointVector& q) const {
  std::array<Transform, kArmJoints + 1> out;
  Transform T;
  for (int i = 0; i < kArmJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const DhRow& r = arm_.dh[k];
    appendLink(T, q[i] + r.theta_offset, r.a, r.d, cos_alpha_[k], sin_alpha_[k]);
    out[k + 1] = T;
  }
  return out;
}

ArmKinematicsState ArmKinematics::forwardWithJacobian(const JointVector& q) const {
  // Joint i turns about z of frame i-1; keep those axes and origins.
  std::array<Vec3, kArmJoints> z_axis;
  std::array<Vec3, kArmJoints> origin;
  Transform T;
  for (int i = 0; i < kArmJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    z_axis[k] = T.R.col(2);
    origin[k] = T.t;
    const DhRow& r = arm_.dh[k];
    appendLink(T, q[i] + r.theta_offset, r.a, r.d, cos_alpha_[k], sin_alpha_[k]);
  }
  ArmKinematicsState out;
  out.T_G_R = T;
  for (int i = 0; i < kArmJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    out.J_G_R.block<3, 1>(0, i) = z_axis[k].cross(T.t - origin[k]);
    out.J_G_R.block<3, 1>(3, i) = z_axis[k];
  }
  return out;
}

Transform forwardKinematics(const ArmModel& arm, const JointVector& q) { return ArmKinematics(arm).forward(q); }

ArmKinematicsState forwardKinematicsWithJacobian(const ArmModel& arm, const JointVector& q) {
  return ArmKinematics(arm).forwardWithJacobian(q);
}

ArmJacobian flangeJacobian(const ArmModel& arm, const JointVector& q) {
  return forwardKinematicsWithJacobian(arm, q).J_G_R;
}

bool withinJointLimits(const ArmModel& arm, const JointVector& q) {
  for (int i = 0; i < kArmJoints; ++i) {
    const auto& lim = arm.limits[static_cast<std::size_t>(i)];
    if (!(q[i] >= lim.min && q[i] <= lim.max)) return false;
  }
  return true;
}

}  // namespace dentibot::control
