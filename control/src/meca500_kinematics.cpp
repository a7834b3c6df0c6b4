#include "dentibot/control/meca500_kinematics.h"

#include <cmath>

namespace dentibot::control {
namespace {

// One DH link transform Rz(theta) Tz(d) Tx(a) Rx(alpha), written out.
Transform dhLink(const DhRow& row, double q) {
  const double th = q + row.theta_offset;
  const double ct = std::cos(th), st = std::sin(th);
  const double ca = std::cos(row.alpha), sa = std::sin(row.alpha);
  Transform T;
  T.R << ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca;
  T.t << row.a * ct, row.a * st, row.d;
  return T;
}

}  // namespace

Transform forwardKinematics(const ArmModel& arm, const JointVector& q) {
  Transform T;
  for (int i = 0; i < kArmJoints; ++i) T = T * dhLink(arm.dh[static_cast<std::size_t>(i)], q[i]);
  return T;
}

ArmKinematicsState forwardKinematicsWithJacobian(const ArmModel& arm, const JointVector& q) {
  // Joint i turns about z of frame i-1; keep those axes and origins.
  std::array<Vec3, kArmJoints> z_axis;
  std::array<Vec3, kArmJoints> origin;
  Transform T;
  for (int i = 0; i < kArmJoints; ++i) {
    const auto k = static_cast<std::size_t>(i);
    z_axis[k] = T.R.col(2);
    origin[k] = T.t;
    T = T * dhLink(arm.dh[k], q[i]);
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
