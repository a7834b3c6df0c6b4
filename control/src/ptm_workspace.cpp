#include "dentibot/control/ptm_workspace.h"

#include <cmath>

namespace dentibot::control {

Transform s1WorkspacePose(const Transform& T_B_A_nominal, double h, double r, double angle, double roll,
                          double pitch, double yaw) {
  const Vec3 d(r * std::cos(angle), r * std::sin(angle), h);
  const Mat3 R_d = rotX(roll) * rotY(pitch) * rotZ(yaw);
  return Transform::fromParts(R_d * T_B_A_nominal.R, T_B_A_nominal.t + d);
}

}  // namespace dentibot::control
